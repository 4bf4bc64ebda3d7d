#include "plant/sine_excitation.hpp"

#include <cmath>
#include <cstdio>

#include "common/config_error.hpp"

namespace activeseat {
namespace {
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

void RequireExactlyOneAmplitude(const std::string& acceleration_field, double acceleration,
                                const std::string& displacement_field, double displacement) {
  RequireNonNegative(acceleration_field, acceleration);
  RequireNonNegative(displacement_field, displacement);
  if ((acceleration > 0.0) == (displacement > 0.0)) {
    throw ConfigError(acceleration_field,
                      "= " + FormatValue(acceleration) + " and " + displacement_field + " = " +
                          FormatValue(displacement) + " (set exactly one of them > 0)");
  }
}

SineExcitation::SineExcitation(const SineParams& params) : params_(params) {
  RequirePositive("frequency_hz", params.frequency_hz);
  RequireExactlyOneAmplitude("acceleration_amplitude_m_per_s2",
                             params.acceleration_amplitude_m_per_s2, "displacement_amplitude_m",
                             params.displacement_amplitude_m);
  RequirePositive("duration_s", params.duration_s);
  RequireFadesFit(params.fade_in_s, params.fade_out_s, params.duration_s);
  omega_rad_per_s_ = kTwoPi * params.frequency_hz;
  displacement_amplitude_m_ =
      params.displacement_amplitude_m > 0.0
          ? params.displacement_amplitude_m
          : params.acceleration_amplitude_m_per_s2 / (omega_rad_per_s_ * omega_rad_per_s_);
  envelope_ = FadeEnvelope(params.fade_in_s, params.fade_out_s, params.duration_s);
}

double SineExcitation::acceleration_amplitude_m_per_s2() const noexcept {
  return displacement_amplitude_m_ * omega_rad_per_s_ * omega_rad_per_s_;
}

PlatformMotion SineExcitation::Evaluate(double t_s) const noexcept {
  if (!(t_s >= 0.0)) return {};
  if (t_s > params_.duration_s) {
    const double t = params_.duration_s;
    return {
        FadedSine(displacement_amplitude_m_, omega_rad_per_s_, t, envelope_.At(t)).displacement_m,
        0.0, 0.0};
  }
  return FadedSine(displacement_amplitude_m_, omega_rad_per_s_, t_s, envelope_.At(t_s));
}

std::string SineExcitation::name() const {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "sine %g Hz, %g m/s² (%g mm)", params_.frequency_hz,
                acceleration_amplitude_m_per_s2(), 1e3 * displacement_amplitude_m_);
  return buf;
}

}  // namespace activeseat
