#include "common/config_error.hpp"

#include <cstdio>

namespace activeseat {

std::string FormatValue(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", value);
  return buf;
}

void RequireFinite(const std::string& field, double value) {
  if (!std::isfinite(value))
    throw ConfigError(field, "= " + FormatValue(value) + " (must be finite)");
}

void RequirePositive(const std::string& field, double value) {
  if (!std::isfinite(value) || value <= 0.0)
    throw ConfigError(field, "= " + FormatValue(value) + " (must be finite and > 0)");
}

void RequireNonNegative(const std::string& field, double value) {
  if (!std::isfinite(value) || value < 0.0)
    throw ConfigError(field, "= " + FormatValue(value) + " (must be finite and >= 0)");
}

void RequireAtLeast(const std::string& field, int value, int lo) {
  if (value < lo)
    throw ConfigError(field,
                      "= " + std::to_string(value) + " (must be >= " + std::to_string(lo) + ")");
}

void RequireInRange(const std::string& field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi)
    throw ConfigError(field, "= " + FormatValue(value) + " (must be in [" + FormatValue(lo) + ", " +
                                 FormatValue(hi) + "])");
}

}  // namespace activeseat
