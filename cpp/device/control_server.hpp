// The control socket of activeseatd: JSON lines over AF_UNIX (docs/rig.md, "Control socket").
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "device/daemon_config.hpp"

namespace activeseat {

/// Who is on the other end of a connection (SO_PEERCRED).
struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
};

/// A refused request: `code` is one of the contract's error codes ("bad_request",
/// "unknown_command", "invalid_argument", "rejected", "internal").
class ControlError : public std::runtime_error {
 public:
  ControlError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const noexcept { return code_; }

 private:
  std::string code_;
};

/// The commands behind the socket. Handle runs on the server thread, one request at a time (so
/// replies are in order), and returns the result object or throws ControlError (a failed
/// request must change nothing). Any other exception is reported as "internal".
class ControlHandler {
 public:
  virtual ~ControlHandler() = default;
  virtual nlohmann::json Handle(const std::string& cmd, const nlohmann::json& request,
                                const PeerCredentials& peer) = 0;
};

/// Whether `peer` may use the socket under `settings`, for a daemon running as `owner_uid`: uid 0
/// (if allow_root), the owner (if allow_owner), a uid in allowed_uids or a gid in allowed_gids —
/// the peer's primary gid or any supplementary group of its account (PeerGroups).
bool PeerAllowed(const ControlSettings& settings, uid_t owner_uid, const PeerCredentials& peer);

/// The groups of `uid`: `gid` (the peer's primary group), then the account's supplementary groups
/// (getgrouplist on the uid's passwd entry; only `gid` if the uid has no account).
std::vector<gid_t> PeerGroups(uid_t uid, gid_t gid);

/// The reply line (without '\n') to one request line: framing and validation of the contract
/// (JSON object with a string "cmd"; "id" echoed, null if absent), then the handler.
std::string HandleRequestLine(ControlHandler& handler, const std::string& line,
                              const PeerCredentials& peer);

inline constexpr std::size_t kMaxRequestLineBytes = 64 * 1024;
/// Connections served at once; one more gets one "rejected" error line and is closed.
inline constexpr std::size_t kMaxControlClients = 16;

/// The socket server: one thread with poll() over the listening socket, the clients and an
/// eventfd for stopping. Each connection's peer is checked once with SO_PEERCRED (unauthorised:
/// one "unauthorized" error line, then closed). Lines longer than kMaxRequestLineBytes get a
/// "bad_request" error and the connection is closed. Replies are written in order; a client that
/// does not read them is buffered (and closed beyond 1 MiB of unread replies). At most
/// kMaxControlClients connections; after an accept error (EMFILE, ...) accepting pauses 100 ms
/// instead of spinning on the readable listening socket.
class ControlServer {
 public:
  ControlServer(const ControlSettings& settings, ControlHandler& handler);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  /// Creates the socket (mode 0660; a stale socket file nobody listens on is removed; throws
  /// ConfigError("control.socket", ...) if a daemon listens on it or it cannot be bound) and
  /// starts the thread.
  void Start();
  /// Stops the thread, closes every connection and removes the socket file. Idempotent.
  void Stop();
  const std::string& path() const noexcept { return settings_.socket; }
  /// Connections refused by the SO_PEERCRED check.
  std::uint64_t unauthorized() const noexcept { return unauthorized_.load(); }
  /// Connections refused because kMaxControlClients were connected.
  std::uint64_t rejected() const noexcept { return rejected_.load(); }

 private:
  void Loop();

  ControlSettings settings_;
  ControlHandler& handler_;
  uid_t owner_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  std::thread thread_;
  std::atomic<std::uint64_t> unauthorized_{0};
  std::atomic<std::uint64_t> rejected_{0};
};

}  // namespace activeseat
