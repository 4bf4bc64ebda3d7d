// Streaming (one sample at a time) forms of the ISO 2631-1 record metrics: weighted r.m.s., VDV,
// r.m.s. and peak, for long runs whose signals are not stored (sim/batch_runner.hpp).
#pragma once

#include <cmath>
#include <cstddef>

#include "metrics/iso2631_weighting.hpp"

namespace activeseat {

/// Running sums of one signal a[n]: count, Σ a², Σ a⁴ and max |a|. Add() is RT-safe (noexcept,
/// no allocation). The sums are accumulated in sample order, as the batch functions of
/// vibration_metrics.hpp do, so Rms() equals Rms(a) and Peak() equals Peak(a) of the same record
/// exactly.
class StreamingStats {
 public:
  void Add(double a) noexcept {
    const double a2 = a * a;
    sum_squares_ += a2;
    sum_fourth_ += a2 * a2;
    if (std::abs(a) > peak_) peak_ = std::abs(a);
    ++count_;
  }
  std::size_t count() const noexcept { return count_; }
  /// [(1/N) Σ a²]^½ [unit of a]; NaN before the first sample.
  double Rms() const noexcept;
  /// max |a| [unit of a]; 0 before the first sample.
  double Peak() const noexcept { return peak_; }
  /// (Σ a⁴ / fs)^¼ [unit of a · s^¼]: the VDV of ISO 2631-1 Eq. 5 when a is weighted.
  double FourthPowerDose(double fs_hz) const noexcept;

 private:
  std::size_t count_ = 0;
  double sum_squares_ = 0.0;
  double sum_fourth_ = 0.0;
  double peak_ = 0.0;
};

/// A weighting filter followed by StreamingStats of its output: for an acceleration record fed
/// sample by sample from zero filter state, Rms() is WeightedRms(), Vdv() is Vdv(ApplyWeighting())
/// and the ratio of two of them is Seat() (ISO 10326-1), each to the last bit of the batch forms
/// with the same fs and weighting. Add() is RT-safe.
class StreamingWeightedStats {
 public:
  /// @throws ConfigError as DesignWeightingFilter().
  StreamingWeightedStats(Weighting weighting, double fs_hz,
                         Discretization method = Discretization::kPrewarpedBilinear);
  /// Weights one sample a[n] [m/s²] and accumulates it.
  void Add(double a) noexcept { stats_.Add(filter_.Step(a)); }
  /// Weighted r.m.s. a_w [m/s²] (ISO 2631-1 Eq. 1).
  double Rms() const noexcept { return stats_.Rms(); }
  /// VDV [m/s^1.75] (ISO 2631-1 Eq. 5).
  double Vdv() const noexcept { return stats_.FourthPowerDose(fs_hz_); }
  /// max |a_w| [m/s²].
  double Peak() const noexcept { return stats_.Peak(); }
  std::size_t count() const noexcept { return stats_.count(); }

 private:
  WeightingFilter filter_;
  StreamingStats stats_;
  double fs_hz_;
};

}  // namespace activeseat
