#include "plant/shock_excitation.hpp"

#include <cmath>
#include <cstdio>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.141592653589793;

// One half-sine acceleration piece ẍ = p sin(πr/ℓ), entered with displacement x_s and velocity v_s.
PlatformMotion HalfSinePiece(double x_s, double v_s, double p, double length_s, double r) noexcept {
  const double arg = kPi * r / length_s;
  const double l_over_pi = length_s / kPi;
  return {x_s + v_s * r + p * l_over_pi * (r - l_over_pi * std::sin(arg)),
          v_s + p * l_over_pi * (1.0 - std::cos(arg)), p * std::sin(arg)};
}

// x_peak / A = −D²(k/(2π) + 1/π²).
double PeakDisplacementPerAcceleration(const HalfSineShockParams& p) {
  const double d = p.pulse_duration_s;
  return -d * d * (p.compensation_ratio / (2.0 * kPi) + 1.0 / (kPi * kPi));
}

}  // namespace

HalfSineShockExcitation::HalfSineShockExcitation(const HalfSineShockParams& params)
    : params_(params) {
  RequireFinite("peak_acceleration_m_per_s2", params.peak_acceleration_m_per_s2);
  RequireFinite("peak_displacement_m", params.peak_displacement_m);
  if ((params.peak_acceleration_m_per_s2 != 0.0) == (params.peak_displacement_m != 0.0)) {
    throw ConfigError("peak_acceleration_m_per_s2",
                      "= " + FormatValue(params.peak_acceleration_m_per_s2) +
                          " and peak_displacement_m = " + FormatValue(params.peak_displacement_m) +
                          " (set exactly one of them non-zero)");
  }
  RequirePositive("pulse_duration_s", params.pulse_duration_s);
  if (!(params.compensation_ratio >= 1.0) || !std::isfinite(params.compensation_ratio)) {
    throw ConfigError("compensation_ratio",
                      "= " + FormatValue(params.compensation_ratio) + " (must be finite and >= 1)");
  }
  RequireNonNegative("start_s", params.start_s);
  RequirePositive("duration_s", params.duration_s);
  const double end_s =
      params.start_s + (2.0 * params.compensation_ratio + 1.0) * params.pulse_duration_s;
  if (end_s > params.duration_s) {
    throw ConfigError("duration_s",
                      "= " + FormatValue(params.duration_s) +
                          " (the pulses end at start_s + (2·compensation_ratio + 1)·" +
                          "pulse_duration_s = " + FormatValue(end_s) + " s)");
  }
  peak_acceleration_m_per_s2_ =
      params.peak_acceleration_m_per_s2 != 0.0
          ? params.peak_acceleration_m_per_s2
          : params.peak_displacement_m / PeakDisplacementPerAcceleration(params);
}

double HalfSineShockExcitation::peak_displacement_m() const noexcept {
  return peak_acceleration_m_per_s2_ * PeakDisplacementPerAcceleration(params_);
}

double HalfSineShockExcitation::peak_time_s() const noexcept {
  return params_.start_s + (params_.compensation_ratio + 0.5) * params_.pulse_duration_s;
}

PlatformMotion HalfSineShockExcitation::Evaluate(double t_s) const noexcept {
  const double a = peak_acceleration_m_per_s2_;
  const double d = params_.pulse_duration_s;
  const double l = params_.compensation_ratio * d;
  const double b = -a / (2.0 * params_.compensation_ratio);
  const double u = t_s - params_.start_s;
  if (!(u > 0.0) || u >= 2.0 * l + d) return {};  // before, after (back at rest at 0), or NaN
  if (u < l) return HalfSinePiece(0.0, 0.0, b, l, u);
  // State after the pre-pulse: ẋ = −AD/π, x = −AkD²/(2π) = −A·D·L/(2π).
  const double v1 = -a * d / kPi;
  const double x1 = -a * d * l / (2.0 * kPi);
  if (u < l + d) return HalfSinePiece(x1, v1, a, d, u - l);
  // After the main pulse: ẋ = +AD/π, x = x1.
  return HalfSinePiece(x1, -v1, b, l, u - l - d);
}

std::string HalfSineShockExcitation::name() const {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "half-sine shock %g m/s², %g ms (peak %g mm)",
                peak_acceleration_m_per_s2_, 1e3 * params_.pulse_duration_s,
                1e3 * peak_displacement_m());
  return buf;
}

}  // namespace activeseat
