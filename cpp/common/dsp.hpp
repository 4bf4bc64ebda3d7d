// Plain signal checks and statistics on sampled records (finite samples, r.m.s., peak), used by
// the excitation generators in cpp/plant and by the ISO metrics in cpp/metrics.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace activeseat {

/// Throws ConfigError naming `field` unless `x` has at least `min_size` samples, all finite.
void RequireSignal(const std::string& field, const std::vector<double>& x,
                   std::size_t min_size = 1);

/// Unweighted r.m.s. a_rms = [(1/N) Σ a[n]²]^½ [unit of a].
/// @throws ConfigError if `a` is empty or not finite.
double Rms(const std::vector<double>& a);

/// Peak value max_n |a[n]| [unit of a].
/// @throws ConfigError if `a` is empty or not finite.
double Peak(const std::vector<double>& a);

}  // namespace activeseat
