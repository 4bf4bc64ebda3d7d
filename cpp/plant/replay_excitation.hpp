// Replay of a recorded platform acceleration or displacement.
#pragma once

#include <string>
#include <vector>

#include "plant/sampled_excitation.hpp"

namespace activeseat {

/// What a replayed record measures.
enum class ReplayQuantity {
  kAcceleration,  ///< platform acceleration [m/s²]
  kDisplacement,  ///< platform displacement [m]
};

/// Parameters of ReplayExcitation.
struct ReplayParams {
  /// What the values are.
  ReplayQuantity quantity = ReplayQuantity::kAcceleration;
  /// fs of the uniform replay grid [Hz], ≥ 0; 0 = the reciprocal of the median input interval.
  double sample_rate_hz = 0.0;
  /// Zero-phase high-pass corner [Hz], [0, fs/2); 0 = off. Removes slow sensor drift that the
  /// polynomial drift removal of an acceleration cannot (see ReplayExcitation).
  double highpass_hz = 0.0;
  /// Zero-phase low-pass corner [Hz], [0, fs/2); 0 = off. Useful against noise, which a
  /// displacement record's second derivative amplifies.
  double lowpass_hz = 0.0;
  /// Cosine taper of the displacement at each end [s], [0, T/2]; makes the replay start and end at
  /// rest at 0. Default 0.5 s, as the ISO 7096 signals.
  double taper_s = 0.5;
};

/// A recorded platform motion (time, value) turned into an exactly consistent x, ẋ, ẍ:
///  1. The record is checked (≥ 4 samples, equal lengths, all finite, strictly increasing time) and
///     resampled onto t_k = k/fs starting at the first sample (time is shifted to start at 0):
///     linearly for an acceleration, by the natural cubic spline through the samples for a
///     displacement (so a uniformly sampled record at its own rate is reproduced exactly).
///  2. An acceleration is integrated with drift removal (SampledExcitation::FromAcceleration: exact
///     integration from rest, then the least-squares cubic of the displacement is subtracted, which
///     removes a sensor offset and a linear offset drift, the unknown initial velocity and the
///     mean position).
///  3. Optional zero-phase filtering of the displacement (FFT, gain = 4th-order Butterworth
///     magnitudes 1/√(1 + (f_hp/f)⁸) and 1/√(1 + (f/f_lp)⁸)). Filtering x is equivalent to
///     filtering ẍ (the filters are linear and time-invariant) except at the record's ends, where
///     the filter's edge transients stay local instead of being integrated twice into a drift. As
///     in scipy's filtfilt, the record is extended by its point reflections about both ends; the
///     straight line between the ends of the extension is removed before the zero-padded FFT and
///     restored only when there is no high-pass. High-pass edge transients still reach ≈ 1/f_hp
///     into the record: taper or discard that much.
///  4. The displacement is tapered and represented as a natural cubic spline
///     (SampledExcitation::FromDisplacement); without filters an acceleration record keeps its
///     piecewise-linear ẍ (FromAcceleration with the taper). ẋ and ẍ are exact derivatives of x.
/// Immutable; RT-safe Evaluate.
class ReplayExcitation : public SampledExcitation {
 public:
  /// From arrays. `source` only labels name(). @throws ConfigError naming the offending argument
  /// ("time_s", "values", "time_s[i]", "values[i]", or a field of `params`).
  ReplayExcitation(const std::vector<double>& time_s, const std::vector<double>& values,
                   const ReplayParams& params, const std::string& source = "arrays");

  /// From a CSV file: '#' lines and blank lines are skipped, the first other line is the header,
  /// columns are separated by ',' (else ';', else tabs/spaces), names may be quoted. Not RT-safe.
  /// @throws ConfigError("path") if the file cannot be read, ("time_column"/"value_column") if a
  /// column is missing or a cell is not a number (the message gives the line), or as the array
  /// form.
  static ReplayExcitation FromCsv(const std::string& path, const std::string& time_column,
                                  const std::string& value_column, const ReplayParams& params);

  /// The parameters as given.
  const ReplayParams& params() const noexcept { return params_; }

 private:
  ReplayParams params_;
};

}  // namespace activeseat
