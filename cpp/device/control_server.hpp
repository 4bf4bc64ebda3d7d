// The control socket of activeseatd: JSON lines over AF_UNIX (docs/rig.md, "Control socket").
#pragma once

#include <sys/types.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "device/daemon_config.hpp"

namespace activeseat {

/// Who is on the other end of a connection: SO_PEERCRED (pid, uid, primary gid) and the
/// supplementary groups the kernel reports for it (SO_PEERGROUPS, else /proc/<pid>/status).
struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  ///< supplementary groups of the peer process (not its account's)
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
  /// True for the commands that must never wait behind others (disarm, ...): they are handled on
  /// the server thread at once and are the only ones served on a reserved connection. They must
  /// not block. The others run on the server's worker thread, one at a time. Handle may thus
  /// run on two threads at once (one urgent and one other command).
  virtual bool Urgent(const std::string& cmd) const { return cmd.empty(); }
};

/// Whether `peer` may use the socket under `settings`, for a daemon running as `owner_uid`: uid 0
/// (if allow_root), the owner (if allow_owner), a uid in allowed_uids or a gid in allowed_gids —
/// the peer's primary gid or one of the supplementary groups of the peer *process*
/// (`peer.groups`, as the kernel reports them; the account's group list does not count).
bool PeerAllowed(const ControlSettings& settings, uid_t owner_uid, const PeerCredentials& peer);

/// The credentials of the peer of the connected AF_UNIX socket `fd`: SO_PEERCRED, and the
/// supplementary groups from SO_PEERGROUPS (Linux >= 4.13), else from the Groups line of
/// /proc/<pid>/status. False if SO_PEERCRED fails.
bool ReadPeerCredentials(int fd, PeerCredentials* out);

/// Makes sure the directory of the socket `socket_path` exists: if it is missing, creates it
/// (one level, mode 0750, owned by the daemon's user: the default /run/activeseat). Throws
/// ConfigError("control.socket", ...) naming the path, the directory and the reason if it is not
/// a directory or cannot be created (e.g. a daemon that is not root cannot create a folder in
/// /run: create it beforehand, or systemd's RuntimeDirectory=activeseat).
void EnsureSocketDirectory(const std::string& socket_path);

/// A warning ("" if none) when the directory of `socket_path` is writable by other users (such
/// as /tmp): a local user can then create a socket of that name before the daemon does and
/// receive the operator's commands (socket squatting; RigClient checks the server's uid).
std::string SocketDirectoryWarning(const std::string& socket_path);

/// The reply line (without '\n') to one request line: framing and validation of the contract
/// (JSON object with a string "cmd"; "id" echoed, null if absent), then the handler.
std::string HandleRequestLine(ControlHandler& handler, const std::string& line,
                              const PeerCredentials& peer);

inline constexpr std::size_t kMaxRequestLineBytes = 64 * 1024;
/// Connections served at once with every command.
inline constexpr std::size_t kMaxControlClients = 16;
/// Further connections accepted when those are taken: they are served only the urgent commands
/// (ControlHandler::Urgent) and are closed after 2 s without a request. When all are taken, a
/// new connection displaces the one idle for longest (one "rejected" line to it, then closed;
/// one with a request in progress only if none is idle), so idle connections never lock the
/// operator out; only if every connection was accepted in the same turn is the new one refused.
inline constexpr std::size_t kReservedControlClients = 4;
/// Unread request bytes buffered per client; beyond this the server stops reading from it (the
/// kernel's socket buffer then holds the client back).
inline constexpr std::size_t kMaxQueuedRequestBytes = 2 * kMaxRequestLineBytes;

/// The socket server: one thread with poll() over the listening socket, the clients and an
/// eventfd for stopping, and one worker thread for the commands that are not urgent. Each
/// connection's peer is checked once (ReadPeerCredentials, PeerAllowed; unauthorised: one
/// "unauthorized" error line, then closed). Lines longer than kMaxRequestLineBytes get a
/// "bad_request" error and the connection is closed. Requests are taken round-robin, one per
/// client per turn; a client has at most one request in progress and at most
/// kMaxQueuedRequestBytes queued, so no client delays another's urgent request by more than one
/// turn. Replies are written in order per client; a client that does not read them is buffered
/// (and closed beyond 1 MiB of unread replies). A connection without a complete request for
/// control.idle_timeout_s (and none in progress) gets one "rejected" line ("idle") and is closed.
/// At most kMaxControlClients + kReservedControlClients connections; after an accept error
/// (EMFILE, ...) accepting pauses 100 ms instead of spinning on the readable listening socket.
class ControlServer {
 public:
  ControlServer(const ControlSettings& settings, ControlHandler& handler);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  /// Creates the socket's directory if it is missing (EnsureSocketDirectory: mode 0750), then
  /// the socket (mode 0660; a stale socket file nobody listens on is removed; throws
  /// ConfigError("control.socket", ...) if a daemon listens on it or it cannot be bound) and
  /// starts the threads.
  void Start();
  /// Stops the thread, closes every connection and removes the socket file. Idempotent.
  void Stop();
  const std::string& path() const noexcept { return settings_.socket; }
  /// Connections refused by the SO_PEERCRED check.
  std::uint64_t unauthorized() const noexcept { return unauthorized_.load(); }
  /// Connections refused because every slot (reserved ones included) was taken.
  std::uint64_t rejected() const noexcept { return rejected_.load(); }
  /// Connections closed by the idle timeout.
  std::uint64_t idle_closed() const noexcept { return idle_closed_.load(); }
  /// Connections closed to make room for a new one when every slot was taken.
  std::uint64_t evicted() const noexcept { return evicted_.load(); }

 private:
  struct Job {
    std::uint64_t client = 0;
    std::string line;
    PeerCredentials peer;
  };
  struct Done {
    std::uint64_t client = 0;
    std::string reply;
  };
  void Loop();
  void Work();

  ControlSettings settings_;
  ControlHandler& handler_;
  uid_t owner_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  int done_fd_ = -1;  // eventfd: the worker finished a job
  std::thread thread_;
  std::thread worker_;
  std::mutex work_mu_;
  std::condition_variable work_cv_;
  std::deque<Job> jobs_;
  std::deque<Done> done_;
  bool work_stop_ = false;
  std::atomic<std::uint64_t> unauthorized_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> idle_closed_{0};
  std::atomic<std::uint64_t> evicted_{0};
};

}  // namespace activeseat
