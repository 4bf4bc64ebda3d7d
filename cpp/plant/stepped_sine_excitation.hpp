// Stepped-sine schedule: a sequence of sine dwells for steady-state transmissibility measurements.
#pragma once

#include <string>
#include <vector>

#include "plant/excitation.hpp"
#include "plant/fade_envelope.hpp"

namespace activeseat {

/// `count` ≥ 2 frequencies spaced evenly on a log scale from `low_hz` to `high_hz` inclusive
/// (count = 1 gives {low_hz}). @throws ConfigError unless 0 < low_hz ≤ high_hz and count ≥ 1.
std::vector<double> LogSpacedFrequencies(double low_hz, double high_hz, int count);

/// Parameters of SteppedSineExcitation. Defaults follow math.md §5: 0.5–10 Hz, 1.5 m/s² but at
/// most 10 mm displacement at low frequency.
struct SteppedSineParams {
  /// Dwell frequencies f_i [Hz] in playing order, each > 0. Default: 16 log-spaced in 0.5–10 Hz.
  std::vector<double> frequencies_hz = LogSpacedFrequencies(0.5, 10.0, 16);
  /// A: acceleration amplitude of every dwell [m/s²], (0, ∞).
  double acceleration_amplitude_m_per_s2 = 1.5;
  /// X_max: displacement cap [m], ≥ 0; the dwell amplitude is X_i = min(A/ω_i², X_max); 0 = none.
  double max_displacement_m = 0.010;
  /// Settle length in periods (≥ 1), including the fade-in; raised to min_settle_s if shorter.
  int settle_periods = 5;
  /// Minimum settle time [s], ≥ 0 (rounded up to whole periods). Covers the seat's transient.
  double min_settle_s = 2.0;
  /// Measurement window in periods (≥ 1); raised to min_measure_s if shorter.
  int measure_periods = 10;
  /// Minimum measurement time [s], ≥ 0 (rounded up to whole periods).
  double min_measure_s = 2.0;
  /// Cosine fade-in and fade-out length in periods, 0 ≤ fade_periods ≤ settle_periods.
  /// 0 = abrupt starts and stops (velocity jumps between dwells).
  int fade_periods = 2;
};

/// A sequence of sine dwells, each starting and ending at rest. Dwell i with f_i, ω_i = 2πf_i,
/// X_i = min(A/ω_i², X_max), and whole-period counts n_s (settle), n_m (measure), n_f (fade)
/// occupies [t_i, t_i + (n_s + n_m + n_f)/f_i), with t_0 = 0 and t_{i+1} the end of dwell i.
/// With τ = t − t_i and L_i = (n_s + n_m + n_f)/f_i,
///   x_b = X_i e_i(τ) sin(ω_i τ),   e_i = FadeEnvelope(n_f/f_i, n_f/f_i, L_i),
/// and ẋ, ẍ its exact derivatives as in SineExcitation. The fade-in lies inside the settle part
/// and the fade-out follows the measure window, so the window
///   [t_i + n_s/f_i, t_i + (n_s + n_m)/f_i)
/// is a pure sine of amplitude X_i ω_i². Because e_i and its first two derivatives vanish at both
/// ends of every dwell, x, ẋ and ẍ are continuous across dwell boundaries (C² displacement).
/// dwells() reports dwell i as SineDwell{f_i, X_i ω_i², t_i, n_s/f_i, t_i + (n_s + n_m)/f_i}.
/// Immutable; RT-safe Evaluate (binary search over the dwells, no allocation).
class SteppedSineExcitation : public Excitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit SteppedSineExcitation(const SteppedSineParams& params);

  PlatformMotion Evaluate(double t_s) const noexcept override;
  double duration_s() const noexcept override { return dwell_end_s_.back(); }
  std::string name() const override;
  std::vector<SineDwell> dwells() const override { return dwells_; }

  /// The parameters as given.
  const SteppedSineParams& params() const noexcept { return params_; }

 private:
  SteppedSineParams params_;
  std::vector<SineDwell> dwells_;
  std::vector<double> dwell_end_s_;         // end of dwell i including its fade-out [s]
  std::vector<double> displacement_amp_m_;  // X_i [m]
  std::vector<FadeEnvelope> envelopes_;     // e_i
};

}  // namespace activeseat
