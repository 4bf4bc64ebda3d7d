// Resampling of a uniformly sampled signal onto a finer grid (for the fits' RK4 sub-steps).
#pragma once

#include <vector>

namespace activeseat {

/// Values of y at τ = j/P within each sample interval k (j = 0..P−1), then y_{N−1}: length
/// (N−1)·P + 1, exact at the samples. Interior intervals use the four-point Catmull–Rom cubic
/// (error O(T_s⁴·y'''') at the midpoint, for uniform samples); the first and last interval are
/// linear. Needs N >= 2 and P >= 1.
std::vector<double> FineGrid(const std::vector<double>& y, int points_per_interval);

}  // namespace activeseat
