// Which files the rig daemon may read and create for a client, and how it reads them: log file
// names confined to [log].dir, controller files confined to [control].controller_dir, and
// regular files only (docs/rig.md, "Threat model").
#pragma once

#include <string>

#include "common/regular_file.hpp"
#include "device/daemon_config.hpp"

namespace activeseat {

/// Largest controller file load_controller reads [bytes].
constexpr long kMaxControllerFileBytes = kMaxTextFileBytes;

/// The text of the controller file `path` for load_controller: ConfigError("path", ...) naming
/// it unless it is a regular file of at most kMaxControllerFileBytes (a FIFO would block). With
/// `confined_to`, the file opened (symbolic links resolved) must lie inside that directory, else
/// the error says only "not allowed".
std::string ReadControllerText(const std::string& path, const std::string& confined_to = "");

/// `path` with "." and ".." resolved lexically (absolute; "/" for an empty result).
std::string NormalizePath(const std::string& path);

/// The absolute path of `request` (relative to `dir`, or absolute) if it names a file inside
/// `dir` (lexically); else ConfigError("path", "= \"...\" (not allowed)"), which says nothing
/// about the file.
std::string AllowedControllerPath(const std::string& dir, const std::string& request);

/// The start_log file name `name` (request key `key`) for `format`: ControlError
/// invalid_argument naming the key and the value unless it is a plain file name (no '/', no
/// leading '.', no NUL or control characters, at most 200 bytes) ending in the format's suffix.
std::string CheckLogName(const std::string& key, const std::string& name, LogFormat format);

}  // namespace activeseat
