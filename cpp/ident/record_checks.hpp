// Validators for logged records (run before Ceres sees the data: its CHECKs abort the process).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace activeseat {

/// Throws ConfigError(field, ...) unless `t` has at least `min_samples` samples ("too short"),
/// finite,, strictly increasing (no repeated instants). With `uniform`, also unless every step is
/// within 1 % of the mean step (the fits treat the record as uniformly sampled).
void RequireLoggedTime(const std::string& field, const std::vector<double>& t,
                       std::size_t min_samples, bool uniform);

/// Throws ConfigError(field, ...) unless `x` has `n` samples, all finite (names the first bad
/// index and value).
void RequireLoggedSignal(const std::string& field, const std::vector<double>& x, std::size_t n);

/// Throws ConfigError(field, ...) if `x` is constant (max − min <= 1e-12·max(1, |x|max)): a
/// constant input carries no information for the fit.
void RequireVaryingSignal(const std::string& field, const std::vector<double>& x);

/// Throws ConfigError(field, ...) unless 1 <= substeps <= 100 (RK4 steps per sample interval of
/// the models' integration along a record).
void RequireSubsteps(const std::string& field, int substeps);

}  // namespace activeseat
