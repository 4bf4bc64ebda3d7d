// I/O errors: a file or device that cannot be opened, read or written.
#pragma once

#include <stdexcept>
#include <string>

namespace activeseat {

/// Thrown when a file cannot be opened, read, written, closed or renamed (a missing file, no
/// permission, a full disk). The message names the field and the path, as ConfigError's does, e.g.
/// `controller file = "x.toml" (cannot open: No such file or directory)`, and error_number() is
/// the errno of the failed call (0 if there was none). Derives from std::runtime_error; the Python
/// bindings raise OSError(errno, message, path), which Python turns into FileNotFoundError,
/// PermissionError, IsADirectoryError, ... by the errno. Invalid content (a malformed file) is a
/// ConfigError, a programming mistake (a null pointer) a std::logic_error. Never thrown from
/// RT-safe code.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& field, const std::string& message, const std::string& path,
          int error_number)
      : std::runtime_error(field + (message.rfind("=", 0) == 0 ? " " : ": ") + message),
        field_(field),
        message_(message),
        path_(path),
        error_number_(error_number) {}
  /// The dotted name of the field that named the file.
  const std::string& field() const noexcept { return field_; }
  /// The text after the field (what() is the field, a separator and this).
  const std::string& message() const noexcept { return message_; }
  /// The file the failed call was given.
  const std::string& path() const noexcept { return path_; }
  /// errno of the failed call, 0 if none.
  int error_number() const noexcept { return error_number_; }
  /// The same error with `prefix` put before the field.
  IoError Prefixed(const std::string& prefix) const {
    return IoError(prefix + field_, message_, path_, error_number_);
  }

 private:
  std::string field_;
  std::string message_;
  std::string path_;
  int error_number_;
};

}  // namespace activeseat
