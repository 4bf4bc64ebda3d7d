// Configuration errors: invalid user input, named by field and value.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/io_error.hpp"

namespace activeseat {

/// Thrown when a user-supplied configuration value is invalid. The message names the offending
/// field and its value, e.g. `driver_seat.m_d_kg = -3 (must be finite and > 0)`. Derives from
/// std::invalid_argument, which pybind11 maps to Python's ValueError. Never thrown from RT-safe
/// code.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(const std::string& field, const std::string& message)
      : std::invalid_argument(field + (message.rfind("=", 0) == 0 ? " " : ": ") + message),
        field_(field),
        message_(message) {}
  /// The dotted name of the offending field.
  const std::string& field() const noexcept { return field_; }
  /// The text after the field (what() is the field, a separator and this).
  const std::string& message() const noexcept { return message_; }
  /// The same error with `prefix` put before the field (e.g. "calibration." or "file.toml: ").
  ConfigError Prefixed(const std::string& prefix) const {
    return ConfigError(prefix + field_, message_);
  }

 private:
  std::string field_;
  std::string message_;
};

/// Runs `f`; a ConfigError or IoError from it is re-thrown with `prefix` before its field, its
/// message (and errno) kept. For nesting validators of sub-structs:
/// Prefixed("supervisor.", [&] { Validate(s); }).
template <class F>
void Prefixed(const std::string& prefix, F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    throw e.Prefixed(prefix);
  } catch (const IoError& e) {
    throw e.Prefixed(prefix);
  }
}

/// Formats a double for error messages (shortest round-trip-ish form, "nan", "inf").
std::string FormatValue(double value);

/// Throws ConfigError unless `value` is finite.
void RequireFinite(const std::string& field, double value);
/// Throws ConfigError unless `value` is finite and > 0.
void RequirePositive(const std::string& field, double value);
/// Throws ConfigError unless `value` is finite and >= 0.
void RequireNonNegative(const std::string& field, double value);
/// Throws ConfigError unless the integer `value` >= lo.
void RequireAtLeast(const std::string& field, int value, int lo);
/// Throws ConfigError unless `value` is finite and lo <= value <= hi.
void RequireInRange(const std::string& field, double value, double lo, double hi);

}  // namespace activeseat
