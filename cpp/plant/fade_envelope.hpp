// Smooth fade-in / fade-out envelopes shared by the analytic excitations and the sampled tapers.
#pragma once

#include <cmath>

#include "common/config_error.hpp"
#include "plant/excitation.hpp"

namespace activeseat {

/// A scalar envelope and its first two time derivatives at one instant.
struct EnvelopeValue {
  double value = 1.0;         ///< e [-]
  double rate_per_s = 0.0;    ///< ė [1/s]
  double accel_per_s2 = 0.0;  ///< ë [1/s²]
};

/// Cosine ramp w(τ) = τ − sin(2πτ)/(2π) on τ ∈ [0, 1], clamped to 0 below and 1 above.
/// Its derivative w'(τ) = 1 − cos(2πτ) is a raised-cosine (Hann) pulse and w''(τ) = 2π sin(2πτ), so
/// w, w' and w'' are continuous everywhere and w' = w'' = 0 at both ends: an envelope built from it
/// is C², which keeps a faded signal's acceleration continuous. Derivatives are with respect to τ.
/// RT-safe.
inline EnvelopeValue CosineRamp(double tau) noexcept {
  constexpr double kTwoPi = 6.283185307179586;
  if (!(tau > 0.0)) return {0.0, 0.0, 0.0};  // also NaN
  if (tau >= 1.0) return {1.0, 0.0, 0.0};
  const double s = std::sin(kTwoPi * tau);
  return {tau - s / kTwoPi, 1.0 - std::cos(kTwoPi * tau), kTwoPi * s};
}

/// Throws ConfigError naming `fade_in_s` or `fade_out_s` unless both are finite, >= 0 and
/// fade_in_s + fade_out_s <= duration_s. Shared by the excitations with fades.
inline void RequireFadesFit(double fade_in_s, double fade_out_s, double duration_s) {
  RequireNonNegative("fade_in_s", fade_in_s);
  RequireNonNegative("fade_out_s", fade_out_s);
  if (fade_in_s + fade_out_s > duration_s) {
    throw ConfigError("fade_out_s", "= " + FormatValue(fade_out_s) +
                                        " (fade_in_s + fade_out_s must not exceed duration_s = " +
                                        FormatValue(duration_s) + ")");
  }
}

/// e(t) = w(t/T_in)·w((T_end − t)/T_out) with w = CosineRamp: rises from 0 at t = 0 to 1 at T_in
/// and falls from 1 at T_end − T_out to 0 at T_end. A zero fade time disables that side (factor 1).
/// Immutable; RT-safe evaluation.
class FadeEnvelope {
 public:
  FadeEnvelope() = default;
  /// @param fade_in_s T_in ≥ 0 [s]; @param fade_out_s T_out ≥ 0 [s]; @param end_s T_end [s].
  /// The caller validates T_in + T_out ≤ T_end.
  FadeEnvelope(double fade_in_s, double fade_out_s, double end_s) noexcept
      : fade_in_s_(fade_in_s), fade_out_s_(fade_out_s), end_s_(end_s) {}

  /// e, ė, ë at `t_s` [s]. RT-safe.
  EnvelopeValue At(double t_s) const noexcept {
    EnvelopeValue in;
    if (fade_in_s_ > 0.0) {
      const EnvelopeValue w = CosineRamp(t_s / fade_in_s_);
      in = {w.value, w.rate_per_s / fade_in_s_, w.accel_per_s2 / (fade_in_s_ * fade_in_s_)};
    }
    EnvelopeValue out;
    if (fade_out_s_ > 0.0) {
      const EnvelopeValue w = CosineRamp((end_s_ - t_s) / fade_out_s_);
      out = {w.value, -w.rate_per_s / fade_out_s_, w.accel_per_s2 / (fade_out_s_ * fade_out_s_)};
    }
    return {in.value * out.value, in.rate_per_s * out.value + in.value * out.rate_per_s,
            in.accel_per_s2 * out.value + 2.0 * in.rate_per_s * out.rate_per_s +
                in.value * out.accel_per_s2};
  }

 private:
  double fade_in_s_ = 0.0;
  double fade_out_s_ = 0.0;
  double end_s_ = 0.0;
};

/// x = X·e·sin(ωt) and its exact derivatives ẋ = X(ė sin ωt + eω cos ωt),
/// ẍ = X(ë sin ωt + 2ėω cos ωt − eω² sin ωt), for amplitude `amplitude_m` X [m], `omega_rad_per_s`
/// ω and the envelope value `e` at `t_s`. RT-safe.
inline PlatformMotion FadedSine(double amplitude_m, double omega_rad_per_s, double t_s,
                                const EnvelopeValue& e) noexcept {
  const double w = omega_rad_per_s;
  const double s = std::sin(w * t_s);
  const double c = std::cos(w * t_s);
  return {amplitude_m * e.value * s, amplitude_m * (e.rate_per_s * s + e.value * w * c),
          amplitude_m * (e.accel_per_s2 * s + 2.0 * e.rate_per_s * w * c - e.value * w * w * s)};
}

}  // namespace activeseat
