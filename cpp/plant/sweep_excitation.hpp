// Logarithmic (exponential) sine sweep with constant acceleration amplitude.
#pragma once

#include <string>

#include "plant/excitation.hpp"
#include "plant/fade_envelope.hpp"

namespace activeseat {

/// Parameters of LogSweepExcitation.
struct LogSweepParams {
  /// f0: frequency at t = 0 [Hz], (0, ∞). Default from math.md §5 (sweep 0.5–10 Hz).
  double start_frequency_hz = 0.5;
  /// f1: frequency at t = T [Hz], (0, ∞), ≠ f0 (f1 < f0 sweeps downward).
  double end_frequency_hz = 10.0;
  /// A: nominal acceleration amplitude [m/s²], (0, ∞). Default 1.5 m/s² (math.md §5).
  double acceleration_amplitude_m_per_s2 = 1.5;
  /// X_max: soft displacement limit [m], ≥ 0; 0 = none. See LogSweepExcitation.
  double max_displacement_m = 0.0;
  /// T: sweep duration [s], (0, ∞).
  double duration_s = 60.0;
  /// Cosine fade-in length [s], ≥ 0.
  double fade_in_s = 2.0;
  /// Cosine fade-out length [s], ≥ 0, fade_in_s + fade_out_s ≤ T.
  double fade_out_s = 2.0;
};

/// Exponential sweep: f(t) = f0·r^(t/T), r = f1/f0, phase
/// φ(t) = 2π f0 T/ln r · (r^(t/T) − 1), ω(t) = φ̇ = ω0 e^{κt}, κ = ln r / T, φ̈ = κω.
/// Displacement x_b = X(t)·e(t)·sin φ(t), with e the C² FadeEnvelope(fade_in_s, fade_out_s, T) and
/// the amplitude law X(t) = A/√(ω⁴ + c²), c = A/X_max (c = 0 without a limit, i.e. X = A/ω²).
/// Writing g = X·e (ġ, g̈ analytic, with u = ω⁴, u̇ = 4κu: Ẋ = −2κA u (u + c²)^{−3/2},
/// Ẍ = −8κ²A u (u + c²)^{−5/2} (c² − u/2)), the exact derivatives are
///   ẋ = ġ sin φ + g ω cos φ,   ẍ = g̈ sin φ + (2ġω + gκω) cos φ − g ω² sin φ.
/// So the acceleration amplitude is A·e(t) up to terms of relative order |κ|/ω (slow sweeps make
/// them negligible), and with X_max the displacement amplitude tends smoothly to X_max at low
/// frequency (it is A/(√2 ω²) = X_max/√2 where Aω⁻² = X_max). After T the platform holds x(T) at
/// rest (0 with a fade-out). Immutable; RT-safe Evaluate.
class LogSweepExcitation : public Excitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit LogSweepExcitation(const LogSweepParams& params);

  PlatformMotion Evaluate(double t_s) const noexcept override;
  double duration_s() const noexcept override { return params_.duration_s; }
  std::string name() const override;

  /// The parameters as given.
  const LogSweepParams& params() const noexcept { return params_; }
  /// Instantaneous frequency f(t) [Hz] (clamped to [0, T]).
  double FrequencyAt(double t_s) const noexcept;
  /// Phase φ(t) [rad] (clamped to [0, T]).
  double PhaseAt(double t_s) const noexcept;

 private:
  LogSweepParams params_;
  double omega0_rad_per_s_ = 0.0;
  double kappa_per_s_ = 0.0;
  double c2_ = 0.0;  // (A/X_max)² [rad⁴/s⁴]
  FadeEnvelope envelope_;
};

}  // namespace activeseat
