// Single-frequency sinusoidal platform motion with optional smooth fade-in / fade-out.
#pragma once

#include <string>

#include "plant/excitation.hpp"
#include "plant/fade_envelope.hpp"

namespace activeseat {

/// Parameters of SineExcitation. Exactly one of the two amplitudes must be non-zero.
struct SineParams {
  /// f [Hz], (0, ∞). Default 2 Hz: the middle of math.md §5's 0.5–10 Hz test range.
  double frequency_hz = 2.0;
  /// A: steady-state acceleration amplitude [m/s²], ≥ 0 (math.md §5 uses 1.5 m/s²). Gives X = A/ω².
  double acceleration_amplitude_m_per_s2 = 0.0;
  /// X: steady-state displacement amplitude [m], ≥ 0. Gives A = Xω².
  double displacement_amplitude_m = 0.0;
  /// T: duration [s], (0, ∞).
  double duration_s = 10.0;
  /// T_in: length of the cosine fade-in [s], ≥ 0; 0 = start abruptly (velocity jump Xω at t = 0).
  double fade_in_s = 0.0;
  /// T_out: length of the cosine fade-out [s], ≥ 0, T_in + T_out ≤ T; 0 = stop abruptly at T.
  double fade_out_s = 0.0;
};

/// x_b(t) = X·e(t)·sin(ωt) on [0, T], ω = 2πf, with e(t) the C² envelope
/// FadeEnvelope(T_in, T_out, T) (e = 1 without fades). Exact derivatives:
///   ẋ = X(ė sin ωt + e ω cos ωt),   ẍ = X(ë sin ωt + 2ė ω cos ωt − e ω² sin ωt).
/// Between the fades ẍ = −Xω² sin ωt exactly; inside a fade of length T_f the acceleration deviates
/// from A·e·sin ωt by terms of relative size ≤ 4/(ωT_f), so use fades of a few periods. With a
/// fade-in the platform starts at rest (x = ẋ = ẍ = 0 at t = 0); after T it holds x(T) at rest (0
/// with a fade-out; otherwise X sin ωT with a velocity jump). Immutable; RT-safe Evaluate.
class SineExcitation : public Excitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit SineExcitation(const SineParams& params);

  PlatformMotion Evaluate(double t_s) const noexcept override;
  double duration_s() const noexcept override { return params_.duration_s; }
  std::string name() const override;

  /// The parameters as given.
  const SineParams& params() const noexcept { return params_; }
  /// X [m], from whichever amplitude was given.
  double displacement_amplitude_m() const noexcept { return displacement_amplitude_m_; }
  /// A = Xω² [m/s²].
  double acceleration_amplitude_m_per_s2() const noexcept;

 private:
  SineParams params_;
  double omega_rad_per_s_ = 0.0;
  double displacement_amplitude_m_ = 0.0;
  FadeEnvelope envelope_;
};

/// Throws ConfigError unless exactly one of `acceleration` (field `acceleration_field`) and
/// `displacement` (field `displacement_field`) is > 0 and both are finite and ≥ 0. Shared by the
/// excitations that accept either amplitude.
void RequireExactlyOneAmplitude(const std::string& acceleration_field, double acceleration,
                                const std::string& displacement_field, double displacement);

}  // namespace activeseat
