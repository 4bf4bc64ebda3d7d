// Reading a user-named text file safely: regular files only, bounded in size, never blocking.
#pragma once

#include <string>

namespace activeseat {

/// Largest configuration, parameter or controller file read [bytes] (1 MiB).
constexpr long kMaxTextFileBytes = 1 << 20;

/// The text of the already opened file `fd` of `path` (closed here, whatever happens), for the
/// key or argument `field`. ConfigError(field, "= \"<path>\" (...)") unless it is a regular file
/// of at most `max_bytes`: fstat is checked before reading, so a FIFO cannot block and /dev/zero
/// cannot exhaust memory. A directory, or a failed fstat or read, is an IoError with its errno.
std::string ReadOpenRegularFile(int fd, const std::string& field, const std::string& path,
                                long max_bytes);

/// ReadOpenRegularFile of `path` opened with O_NONBLOCK (a FIFO with no writer does not block
/// the open); a path that cannot be opened is an IoError naming `field`, the path and errno.
std::string ReadRegularFile(const std::string& path, const std::string& field,
                            long max_bytes = kMaxTextFileBytes);

/// True if `toml_text` has a line that is neither blank nor a comment (an empty or
/// comment-only file has no keys, and would silently give every default).
bool HasTomlContent(const std::string& toml_text);

}  // namespace activeseat
