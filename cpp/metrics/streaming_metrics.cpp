#include "metrics/streaming_metrics.hpp"

#include <cmath>

namespace activeseat {

double StreamingStats::Rms() const noexcept {
  if (count_ == 0) return NAN;
  return std::sqrt(sum_squares_ / static_cast<double>(count_));
}

double StreamingStats::FourthPowerDose(double fs_hz) const noexcept {
  return std::pow(sum_fourth_ / fs_hz, 0.25);
}

StreamingWeightedStats::StreamingWeightedStats(Weighting weighting, double fs_hz,
                                               Discretization method)
    : filter_(weighting, fs_hz, method), fs_hz_(fs_hz) {}

}  // namespace activeseat
