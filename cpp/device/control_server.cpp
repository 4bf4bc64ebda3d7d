#include "device/control_server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <pwd.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

#include "common/config_error.hpp"

namespace activeseat {

using json = nlohmann::json;

namespace {

std::string ErrorLine(const json& id, const std::string& code, const std::string& message) {
  json r = {{"id", id}, {"ok", false}, {"error", {{"code", code}, {"message", message}}}};
  return r.dump(-1, ' ', false, json::error_handler_t::replace);
}

sockaddr_un Address(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path.c_str(), std::min(path.size(), sizeof a.sun_path - 1));
  return a;
}

struct Client {
  int fd = -1;
  PeerCredentials peer;
  std::string in;
  std::string out;
  bool closing = false;  // close once `out` is sent
};

constexpr std::size_t kMaxPendingOut = 1 << 20;

}  // namespace

bool PeerAllowed(const ControlSettings& s, uid_t owner, const PeerCredentials& p) {
  if (s.allow_root && p.uid == 0) return true;
  if (s.allow_owner && p.uid == owner) return true;
  for (auto u : s.allowed_uids)
    if (static_cast<std::int64_t>(p.uid) == u) return true;
  if (s.allowed_gids.empty()) return false;
  for (gid_t pg : PeerGroups(p.uid, p.gid))
    for (auto g : s.allowed_gids)
      if (static_cast<std::int64_t>(pg) == g) return true;
  return false;
}

std::vector<gid_t> PeerGroups(uid_t uid, gid_t gid) {
  std::vector<gid_t> groups{gid};
  long bufsize = ::sysconf(_SC_GETPW_R_SIZE_MAX);
  std::vector<char> buf(static_cast<std::size_t>(bufsize > 0 ? bufsize : 16384));
  passwd pw{};
  passwd* found = nullptr;
  while (::getpwuid_r(uid, &pw, buf.data(), buf.size(), &found) == ERANGE && buf.size() < 1 << 20)
    buf.resize(buf.size() * 2);
  if (!found) return groups;  // no account: the primary gid only
  int n = 32;
  std::vector<gid_t> list;
  for (int tries = 0; tries < 8; ++tries) {
    list.resize(static_cast<std::size_t>(n));
    int m = n;
    if (::getgrouplist(pw.pw_name, gid, list.data(), &m) >= 0) {
      list.resize(static_cast<std::size_t>(m));
      for (gid_t g : list)
        if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
      break;
    }
    n = std::max(m, 2 * n);
  }
  return groups;
}

std::string HandleRequestLine(ControlHandler& handler, const std::string& line,
                              const PeerCredentials& peer) {
  json req = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (req.is_discarded()) return ErrorLine(nullptr, "bad_request", "the request is not JSON");
  if (!req.is_object())
    return ErrorLine(nullptr, "bad_request", "the request is not a JSON object");
  const json id = req.contains("id") ? req["id"] : json(nullptr);
  if (!req.contains("cmd") || !req["cmd"].is_string())
    return ErrorLine(id, "bad_request", "\"cmd\" is missing or not a string");
  const std::string cmd = req["cmd"].get<std::string>();
  try {
    json result = handler.Handle(cmd, req, peer);
    if (!result.is_object()) result = json::object();
    json r = {{"id", id}, {"ok", true}, {"result", result}};
    return r.dump(-1, ' ', false, json::error_handler_t::replace);
  } catch (const ControlError& e) {
    return ErrorLine(id, e.code(), e.what());
  } catch (const std::exception& e) {
    return ErrorLine(id, "internal", e.what());
  }
}

ControlServer::ControlServer(const ControlSettings& settings, ControlHandler& handler)
    : settings_(settings), handler_(handler), owner_(::getuid()) {}

ControlServer::~ControlServer() { Stop(); }

void ControlServer::Start() {
  const std::string& path = settings_.socket;
  if (path.empty() || path.size() >= sizeof(sockaddr_un::sun_path))
    throw ConfigError("control.socket", "= \"" + path + "\" (empty or too long)");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode))
      throw ConfigError("control.socket", "= \"" + path + "\" (exists and is not a socket)");
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a = Address(path);
    const bool listening =
        probe >= 0 && ::connect(probe, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    if (probe >= 0) ::close(probe);
    if (listening)
      throw ConfigError("control.socket", "= \"" + path + "\" (another daemon is listening on it)");
    ::unlink(path.c_str());  // stale
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0)
    throw ConfigError("control.socket", std::string("socket: ") + std::strerror(errno));
  sockaddr_un a = Address(path);
  const mode_t old = ::umask(0117);  // the socket is created 0660
  const int rc = ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::umask(old);
  if (rc != 0 || ::listen(listen_fd_, 16) != 0) {
    const std::string err = std::strerror(errno);
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw ConfigError("control.socket", "= \"" + path + "\" (bind/listen: " + err + ")");
  }
  ::chmod(path.c_str(), 0660);
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  thread_ = std::thread([this] { Loop(); });
}

void ControlServer::Stop() {
  if (thread_.joinable()) {
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
    thread_.join();
  }
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    ::unlink(settings_.socket.c_str());
  }
  if (wake_fd_ >= 0) {
    ::close(wake_fd_);
    wake_fd_ = -1;
  }
}

void ControlServer::Loop() {
  std::vector<std::unique_ptr<Client>> clients;
  std::vector<pollfd> fds;
  auto flush = [](Client& c) {
    while (!c.out.empty()) {
      const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
        return false;
      }
      c.out.erase(0, static_cast<std::size_t>(n));
    }
    return !c.closing;
  };
  // After an accept error other than "no connection pending" (EMFILE, ENFILE, ENOBUFS, ...) the
  // listening socket stays readable: it is left out of the poll set for kAcceptBackoff.
  using SteadyClock = std::chrono::steady_clock;
  constexpr auto kAcceptBackoff = std::chrono::milliseconds(100);
  SteadyClock::time_point backoff_until{};
  for (;;) {
    const auto now = SteadyClock::now();
    const bool backoff = now < backoff_until;
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    fds.push_back({listen_fd_, static_cast<short>(backoff ? 0 : POLLIN), 0});
    for (auto& c : clients)
      fds.push_back({c->fd, static_cast<short>(POLLIN | (c->out.empty() ? 0 : POLLOUT)), 0});
    const int timeout_ms =
        backoff ? static_cast<int>(
                      std::chrono::duration_cast<std::chrono::milliseconds>(backoff_until - now)
                          .count()) +
                      1
                : -1;
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[0].revents) break;
    if (fds[1].revents & POLLIN) {
      for (;;) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
          if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNABORTED)
            backoff_until = SteadyClock::now() + kAcceptBackoff;
          break;
        }
        auto c = std::make_unique<Client>();
        c->fd = fd;
        ucred cred{};
        socklen_t len = sizeof cred;
        const bool have = ::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0;
        c->peer = {cred.pid, cred.uid, cred.gid};
        if (!have || !PeerAllowed(settings_, owner_, c->peer)) {
          ++unauthorized_;
          c->out = ErrorLine(nullptr, "unauthorized",
                             "peer uid " + std::to_string(cred.uid) + " gid " +
                                 std::to_string(cred.gid) + " is not allowed on this socket") +
                   "\n";
          c->closing = true;
          flush(*c);
          ::close(fd);
          continue;
        }
        if (clients.size() >= kMaxControlClients) {
          ++rejected_;
          c->out = ErrorLine(nullptr, "rejected",
                             "too many clients (" + std::to_string(kMaxControlClients) +
                                 " connected); try again later") +
                   "\n";
          c->closing = true;
          flush(*c);
          ::close(fd);
          continue;
        }
        clients.push_back(std::move(c));
      }
    }
    std::vector<bool> drop(clients.size(), false);
    for (std::size_t i = 0; i < clients.size(); ++i) {
      Client& c = *clients[i];
      const short ev = fds[i + 2].revents;
      if (ev & (POLLIN | POLLHUP | POLLERR)) {
        char buf[8192];
        bool eof = false;
        for (;;) {
          const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
          if (n > 0) {
            c.in.append(buf, static_cast<std::size_t>(n));
            if (c.in.size() > 4 * kMaxRequestLineBytes) break;  // handle what we have first
            continue;
          }
          if (n == 0)
            eof = true;
          else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
            eof = true;
          break;
        }
        std::size_t start = 0;
        while (!c.closing) {
          const std::size_t nl = c.in.find('\n', start);
          if (nl == std::string::npos) break;
          if (nl - start > kMaxRequestLineBytes) {
            c.out +=
                ErrorLine(nullptr, "bad_request", "request line longer than 65536 bytes") + "\n";
            c.closing = true;
            break;
          }
          std::string line = c.in.substr(start, nl - start);
          if (!line.empty() && line.back() == '\r') line.pop_back();
          start = nl + 1;
          c.out += HandleRequestLine(handler_, line, c.peer) + "\n";
        }
        c.in.erase(0, start);
        if (!c.closing && c.in.size() > kMaxRequestLineBytes) {
          c.out += ErrorLine(nullptr, "bad_request", "request line longer than 65536 bytes") + "\n";
          c.closing = true;
        }
        if (eof && !c.closing) c.closing = true;
      }
      if (!flush(c) || c.out.size() > kMaxPendingOut) drop[i] = true;
      if (c.closing && c.out.empty()) drop[i] = true;
    }
    for (std::size_t i = clients.size(); i-- > 0;) {
      if (drop[i]) {
        ::close(clients[i]->fd);
        clients.erase(clients.begin() + static_cast<long>(i));
      }
    }
  }
  for (auto& c : clients) ::close(c->fd);
}

}  // namespace activeseat
