#include "plant/sweep_excitation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/config_error.hpp"

namespace activeseat {
namespace {
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

LogSweepExcitation::LogSweepExcitation(const LogSweepParams& params) : params_(params) {
  RequirePositive("start_frequency_hz", params.start_frequency_hz);
  RequirePositive("end_frequency_hz", params.end_frequency_hz);
  if (params.start_frequency_hz == params.end_frequency_hz) {
    throw ConfigError("end_frequency_hz", "= " + FormatValue(params.end_frequency_hz) +
                                              " (must differ from start_frequency_hz; use a sine)");
  }
  RequirePositive("acceleration_amplitude_m_per_s2", params.acceleration_amplitude_m_per_s2);
  RequireNonNegative("max_displacement_m", params.max_displacement_m);
  RequirePositive("duration_s", params.duration_s);
  RequireFadesFit(params.fade_in_s, params.fade_out_s, params.duration_s);
  omega0_rad_per_s_ = kTwoPi * params.start_frequency_hz;
  kappa_per_s_ = std::log(params.end_frequency_hz / params.start_frequency_hz) / params.duration_s;
  if (params.max_displacement_m > 0.0) {
    const double c = params.acceleration_amplitude_m_per_s2 / params.max_displacement_m;
    c2_ = c * c;
  }
  envelope_ = FadeEnvelope(params.fade_in_s, params.fade_out_s, params.duration_s);
}

double LogSweepExcitation::FrequencyAt(double t_s) const noexcept {
  const double t = std::clamp(t_s, 0.0, params_.duration_s);
  return params_.start_frequency_hz * std::exp(kappa_per_s_ * t);
}

double LogSweepExcitation::PhaseAt(double t_s) const noexcept {
  const double t = std::clamp(t_s, 0.0, params_.duration_s);
  return omega0_rad_per_s_ * std::expm1(kappa_per_s_ * t) / kappa_per_s_;
}

PlatformMotion LogSweepExcitation::Evaluate(double t_s) const noexcept {
  if (!(t_s >= 0.0)) return {};
  const bool after_end = t_s > params_.duration_s;
  const double t = after_end ? params_.duration_s : t_s;
  const double k = kappa_per_s_;
  const double amp = params_.acceleration_amplitude_m_per_s2;
  const double w = omega0_rad_per_s_ * std::exp(k * t);
  const double u = w * w * w * w;
  const double q = u + c2_;
  const double root_q = std::sqrt(q);
  // X(t) = A q^{-1/2} and its time derivatives (u̇ = 4κu).
  const double x_amp = amp / root_q;
  const double x_amp_dot = -2.0 * k * amp * u / (q * root_q);
  const double x_amp_ddot = -8.0 * k * k * amp * u * (c2_ - 0.5 * u) / (q * q * root_q);
  const EnvelopeValue e = envelope_.At(t);
  const double g = x_amp * e.value;
  const double g_dot = x_amp_dot * e.value + x_amp * e.rate_per_s;
  const double g_ddot =
      x_amp_ddot * e.value + 2.0 * x_amp_dot * e.rate_per_s + x_amp * e.accel_per_s2;
  const double phi = omega0_rad_per_s_ * std::expm1(k * t) / k;
  const double s = std::sin(phi);
  const double c = std::cos(phi);
  if (after_end) return {g * s, 0.0, 0.0};
  return {g * s, g_dot * s + g * w * c,
          g_ddot * s + (2.0 * g_dot * w + g * k * w) * c - g * w * w * s};
}

std::string LogSweepExcitation::name() const {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "log sweep %g-%g Hz in %g s, %g m/s²", params_.start_frequency_hz,
                params_.end_frequency_hz, params_.duration_s,
                params_.acceleration_amplitude_m_per_s2);
  std::string out = buf;
  if (params_.max_displacement_m > 0.0) {
    std::snprintf(buf, sizeof(buf), " (<= %g mm)", 1e3 * params_.max_displacement_m);
    out += buf;
  }
  return out;
}

}  // namespace activeseat
