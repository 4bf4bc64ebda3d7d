#include "device/file_policy.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "common/regular_file.hpp"
#include "device/control_server.hpp"

namespace activeseat {

using json = nlohmann::json;

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string NormalizePath(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (i <= path.size()) {
    const std::size_t j = std::min(path.find('/', i), path.size());
    const std::string p = path.substr(i, j - i);
    if (p == "..") {
      if (!parts.empty()) parts.pop_back();
    } else if (!p.empty() && p != ".") {
      parts.push_back(p);
    }
    i = j + 1;
  }
  std::string out;
  for (const auto& p : parts) out += "/" + p;
  return out.empty() ? "/" : out;
}

std::string AllowedControllerPath(const std::string& dir, const std::string& request) {
  const std::string shown = json(request).dump(-1, ' ', false, json::error_handler_t::replace);
  if (request.empty() || request.find('\0') != std::string::npos || dir.empty())
    throw ConfigError("path", "= " + shown + " (not allowed)");
  const std::string base = NormalizePath(dir);
  const std::string full = NormalizePath(request[0] == '/' ? request : dir + "/" + request);
  if (full.size() <= base.size() + 1 || full.compare(0, base.size(), base) != 0 ||
      (base != "/" && full[base.size()] != '/'))
    throw ConfigError("path", "= " + shown + " (not allowed)");
  return full;
}

std::string ReadControllerText(const std::string& path, const std::string& confined_to) {
  const std::string where = "= \"" + path + "\" (";
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw IoError("path", where + "cannot be opened: " + std::strerror(err) + ")", path, err);
  }
  if (!confined_to.empty()) {
    // Through symbolic links too: the file opened must lie inside the directory.
    char real_dir[PATH_MAX], real_file[PATH_MAX];
    const std::string link = "/proc/self/fd/" + std::to_string(fd);
    const ssize_t n = ::readlink(link.c_str(), real_file, sizeof real_file - 1);
    const bool have_dir = ::realpath(confined_to.c_str(), real_dir) != nullptr;
    std::string f = n > 0 ? std::string(real_file, static_cast<std::size_t>(n)) : "";
    std::string d = have_dir ? std::string(real_dir) : "";
    if (d != "/") d += "/";
    if (!have_dir || n <= 0 || f.compare(0, d.size(), d) != 0) {
      ::close(fd);
      throw ConfigError("path", where + "not allowed)");
    }
  }
  return ReadOpenRegularFile(fd, "path", path, kMaxControllerFileBytes);
}

// The file name of start_log: a name in [log].dir, never a path (docs/rig.md, "Threat model").
std::string CheckLogName(const std::string& key, const std::string& name, LogFormat format) {
  const std::string suffix = format == LogFormat::kCsv ? ".csv" : ".h5";
  const std::string shown = json(name).dump(-1, ' ', false, json::error_handler_t::replace);
  auto bad = [&](const std::string& why) {
    return ControlError("invalid_argument", key + " = " + shown + " (" + why + ")");
  };
  if (name.empty()) throw bad("must not be empty");
  if (name.find('\0') != std::string::npos) throw bad("contains a NUL byte");
  if (name.find('/') != std::string::npos)
    throw bad("a file name in [log].dir is required, not a path: no '/'");
  if (name == "." || name == ".." || name[0] == '.') throw bad("must not start with '.'");
  if (name.size() > 200) throw bad("longer than 200 bytes");
  for (unsigned char ch : name)
    if (ch < 0x20 || ch == 0x7f) throw bad("contains a control character");
  if (!EndsWith(name, suffix) || name.size() == suffix.size())
    throw bad("the name of a " + std::string(LogFormatName(format)) + " log ends in " + suffix);
  return name;
}

}  // namespace activeseat
