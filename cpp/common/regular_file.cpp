#include "common/regular_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/config_error.hpp"
#include "common/io_error.hpp"

namespace activeseat {

std::string ReadOpenRegularFile(int fd, const std::string& field, const std::string& path,
                                long max_bytes) {
  const std::string where = "= \"" + path + "\" (";
  auto fail = [&](const std::string& why) {
    ::close(fd);
    return ConfigError(field, where + why + ")");
  };
  // A failed call: an IoError with its errno.
  auto io_fail = [&](const std::string& why, int err) {
    ::close(fd);
    return IoError(field, where + why + ")", path, err);
  };
  struct stat sb {};
  if (::fstat(fd, &sb) != 0) {
    const int err = errno;
    throw io_fail(std::string("fstat failed: ") + std::strerror(err), err);
  }
  if (S_ISDIR(sb.st_mode)) throw io_fail("a directory, not a regular file", EISDIR);
  if (!S_ISREG(sb.st_mode)) throw fail("not a regular file");
  if (sb.st_size > max_bytes) throw fail("larger than " + std::to_string(max_bytes) + " bytes");
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      throw io_fail(std::string("read failed: ") + std::strerror(err), err);
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > static_cast<std::size_t>(max_bytes))  // grew while being read
      throw fail("larger than " + std::to_string(max_bytes) + " bytes");
  }
  ::close(fd);
  return text;
}

std::string ReadRegularFile(const std::string& path, const std::string& field, long max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw IoError(field, "= \"" + path + "\" (cannot open: " + std::strerror(err) + ")", path, err);
  }
  return ReadOpenRegularFile(fd, field, path, max_bytes);
}

bool HasTomlContent(const std::string& toml_text) {
  std::size_t i = 0;
  while (i < toml_text.size()) {
    std::size_t j = toml_text.find('\n', i);
    if (j == std::string::npos) j = toml_text.size();
    const std::size_t k = toml_text.find_first_not_of(" \t\r", i);
    if (k < j && toml_text[k] != '#') return true;
    i = j + 1;
  }
  return false;
}

}  // namespace activeseat
