#include "ident/record_checks.hpp"

#include <algorithm>
#include <cmath>

#include "common/config_error.hpp"

namespace activeseat {

void RequireLoggedTime(const std::string& field, const std::vector<double>& t,
                       std::size_t min_samples, bool uniform) {
  if (t.size() < min_samples)
    throw ConfigError(field, "too short: " + std::to_string(t.size()) +
                                 " samples (the model needs >= " + std::to_string(min_samples) +
                                 ")");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]))
      throw ConfigError(field + "[" + std::to_string(k) + "]",
                        "= " + FormatValue(t[k]) + " (must be finite)");
    if (k > 0 && !(t[k] > t[k - 1]))
      throw ConfigError(field + "[" + std::to_string(k) + "]",
                        "= " + FormatValue(t[k]) + " after " + FormatValue(t[k - 1]) +
                            (t[k] == t[k - 1] ? " (repeated time)" : " (time not sorted)") +
                            "; time must be strictly increasing");
  }
  if (uniform && t.size() >= 2) {
    const double mean = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    for (std::size_t k = 1; k < t.size(); ++k) {
      const double dt = t[k] - t[k - 1];
      if (std::abs(dt - mean) > 0.01 * mean)
        throw ConfigError(field + "[" + std::to_string(k) + "]",
                          "step " + FormatValue(dt) + " s differs from the mean step " +
                              FormatValue(mean) + " s by more than 1 % (uniform sampling needed)");
    }
  }
}

void RequireLoggedSignal(const std::string& field, const std::vector<double>& x, std::size_t n) {
  if (x.size() != n)
    throw ConfigError(field, "has " + std::to_string(x.size()) + " samples, time has " +
                                 std::to_string(n) + " (lengths must match)");
  for (std::size_t k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k]))
      throw ConfigError(field + "[" + std::to_string(k) + "]",
                        "= " + FormatValue(x[k]) + " (must be finite)");
}

void RequireVaryingSignal(const std::string& field, const std::vector<double>& x) {
  if (x.empty()) return;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double mag = std::max(std::abs(*lo), std::abs(*hi));
  if (*hi - *lo <= 1e-12 * std::max(1.0, mag))
    throw ConfigError(field, "constant input (every sample = " + FormatValue(*lo) +
                                 "): it carries no information for the fit");
}

void RequireSubsteps(const std::string& field, int substeps) {
  if (substeps < 1 || substeps > 100)
    throw ConfigError(field, "= " + std::to_string(substeps) + " (must be 1..100)");
}

}  // namespace activeseat
