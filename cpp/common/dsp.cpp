#include "common/dsp.hpp"

#include <algorithm>
#include <cmath>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

double SumSquares(const std::vector<double>& a) {
  double s = 0.0;
  for (double v : a) s += v * v;
  return s;
}

}  // namespace

void RequireSignal(const std::string& field, const std::vector<double>& x, std::size_t min_size) {
  if (x.size() < min_size) {
    throw ConfigError(field, "has " + std::to_string(x.size()) + " samples (needs at least " +
                                 std::to_string(min_size) + ")");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw ConfigError(field,
                        "[" + std::to_string(i) + "] = " + FormatValue(x[i]) + " (must be finite)");
    }
  }
}

double Rms(const std::vector<double>& a) {
  RequireSignal("a", a);
  return std::sqrt(SumSquares(a) / static_cast<double>(a.size()));
}

double Peak(const std::vector<double>& a) {
  RequireSignal("a", a);
  double p = 0.0;
  for (double v : a) p = std::max(p, std::abs(v));
  return p;
}

}  // namespace activeseat
