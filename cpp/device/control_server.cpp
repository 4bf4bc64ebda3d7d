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
#include <fstream>
#include <sstream>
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
  std::uint64_t id = 0;
  int fd = -1;
  PeerCredentials peer;
  std::string in;
  std::string out;
  bool closing = false;   // close once `out` is sent
  bool eof = false;       // the peer shut down its side: serve what is queued, then close
  bool busy = false;      // a request is at the worker
  bool reserved = false;  // on a reserved slot: urgent commands only
  std::chrono::steady_clock::time_point last_request;
};

constexpr std::size_t kMaxPendingOut = 1 << 20;
constexpr double kReservedIdleS = 2.0;

// The "cmd" of a request line if it is a JSON object with a string cmd, else "".
std::string CommandOf(const std::string& line) {
  const json req = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (!req.is_object() || !req.contains("cmd") || !req["cmd"].is_string()) return "";
  return req["cmd"].get<std::string>();
}

}  // namespace

bool PeerAllowed(const ControlSettings& s, uid_t owner, const PeerCredentials& p) {
  if (s.allow_root && p.uid == 0) return true;
  if (s.allow_owner && p.uid == owner) return true;
  for (auto u : s.allowed_uids)
    if (static_cast<std::int64_t>(p.uid) == u) return true;
  for (auto g : s.allowed_gids) {
    if (static_cast<std::int64_t>(p.gid) == g) return true;
    for (gid_t pg : p.groups)
      if (static_cast<std::int64_t>(pg) == g) return true;
  }
  return false;
}

bool ReadPeerCredentials(int fd, PeerCredentials* out) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) return false;
  out->pid = cred.pid;
  out->uid = cred.uid;
  out->gid = cred.gid;
  out->groups.clear();
#ifdef SO_PEERGROUPS
  std::vector<gid_t> g(64);
  for (int tries = 0; tries < 4; ++tries) {
    socklen_t glen = static_cast<socklen_t>(g.size() * sizeof(gid_t));
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, g.data(), &glen) == 0) {
      g.resize(glen / sizeof(gid_t));
      out->groups = g;
      return true;
    }
    if (errno != ERANGE) break;
    g.resize(std::max<std::size_t>(glen / sizeof(gid_t) + 1, g.size() * 2));
  }
#endif
  // Older kernels: the Groups line of the peer's /proc status (the process's own groups).
  std::ifstream in("/proc/" + std::to_string(cred.pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("Groups:", 0) == 0) {
      std::istringstream ss(line.substr(7));
      unsigned long v;
      while (ss >> v) out->groups.push_back(static_cast<gid_t>(v));
    }
  return true;
}

namespace {
std::string SocketDirectory(const std::string& socket_path) {
  const auto slash = socket_path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return socket_path.substr(0, slash);
}
}  // namespace

void EnsureSocketDirectory(const std::string& socket_path) {
  const std::string dir = SocketDirectory(socket_path);
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      throw ConfigError("control.socket",
                        "= \"" + socket_path + "\" (" + dir + " is not a directory)");
    return;
  }
  const int stat_errno = errno;
  if (stat_errno == ENOENT && ::mkdir(dir.c_str(), 0750) == 0) {
    ::chmod(dir.c_str(), 0750);  // whatever the umask
    return;
  }
  const int err = stat_errno == ENOENT ? errno : stat_errno;
  if (err == EEXIST) return;  // created meanwhile (another daemon starting)
  throw ConfigError("control.socket", "= \"" + socket_path + "\" (cannot create its directory " +
                                          dir + ": " + std::strerror(err) +
                                          "; create it, mode 0750 and owned by the daemon's user "
                                          "(systemd: RuntimeDirectory=activeseat), or set "
                                          "[control].socket to a directory the daemon owns)");
}

std::string SocketDirectoryWarning(const std::string& socket_path) {
  const std::string dir = SocketDirectory(socket_path);
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !(st.st_mode & S_IWOTH)) return "";
  return "control.socket = \"" + socket_path + "\": its directory " + dir +
         " is writable by every user, so a local user can create a socket of that name first and "
         "receive the operator's commands; use a directory only the daemon's user can write (the "
         "default /run/activeseat)";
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
  EnsureSocketDirectory(path);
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
  done_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  {
    std::lock_guard<std::mutex> lk(work_mu_);
    work_stop_ = false;
    jobs_.clear();
    done_.clear();
  }
  worker_ = std::thread([this] { Work(); });
  thread_ = std::thread([this] { Loop(); });
}

void ControlServer::Work() {
  std::unique_lock<std::mutex> lk(work_mu_);
  for (;;) {
    work_cv_.wait(lk, [this] { return work_stop_ || !jobs_.empty(); });
    if (work_stop_) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lk.unlock();
    Done d{job.client, HandleRequestLine(handler_, job.line, job.peer)};
    lk.lock();
    done_.push_back(std::move(d));
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(done_fd_, &one, sizeof one);
  }
}

void ControlServer::Stop() {
  if (thread_.joinable()) {
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
    thread_.join();
  }
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lk(work_mu_);
      work_stop_ = true;
    }
    work_cv_.notify_all();
    worker_.join();
  }
  if (done_fd_ >= 0) {
    ::close(done_fd_);
    done_fd_ = -1;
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
  using SteadyClock = std::chrono::steady_clock;
  std::vector<std::unique_ptr<Client>> clients;
  std::vector<pollfd> fds;
  std::uint64_t next_id = 1;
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
  auto refuse = [](int fd, const std::string& code, const std::string& message) {
    const std::string line = ErrorLine(nullptr, code, message) + "\n";
    [[maybe_unused]] ssize_t n = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    ::close(fd);
  };
  // One complete line of `c`, if any (the line is removed from c.in); a line that is too long
  // closes the connection.
  auto next_line = [](Client& c, std::string* line) {
    const std::size_t nl = c.in.find('\n');
    if (nl == std::string::npos) {
      if (c.in.size() > kMaxRequestLineBytes) {
        c.out += ErrorLine(nullptr, "bad_request", "request line longer than 65536 bytes") + "\n";
        c.closing = true;
      }
      return false;
    }
    if (nl > kMaxRequestLineBytes) {
      c.out += ErrorLine(nullptr, "bad_request", "request line longer than 65536 bytes") + "\n";
      c.closing = true;
      return false;
    }
    *line = c.in.substr(0, nl);
    c.in.erase(0, nl + 1);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  };
  const auto idle = std::chrono::duration<double>(settings_.idle_timeout_s);
  const auto reserved_idle =
      std::chrono::duration<double>(std::min(settings_.idle_timeout_s, kReservedIdleS));
  // After an accept error other than "no connection pending" (EMFILE, ENFILE, ENOBUFS, ...) the
  // listening socket stays readable: it is left out of the poll set for kAcceptBackoff.
  constexpr auto kAcceptBackoff = std::chrono::milliseconds(100);
  SteadyClock::time_point backoff_until{};
  bool more = false;  // a client has a complete line waiting: poll without blocking
  for (;;) {
    auto now = SteadyClock::now();
    const bool backoff = now < backoff_until;
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    fds.push_back({done_fd_, POLLIN, 0});
    fds.push_back({listen_fd_, static_cast<short>(backoff ? 0 : POLLIN), 0});
    double wait_s = 3600.0;
    for (auto& c : clients) {
      const bool read = !c->closing && !c->eof && c->in.size() < kMaxQueuedRequestBytes;
      const short events = static_cast<short>((read ? POLLIN : 0) | (c->out.empty() ? 0 : POLLOUT));
      fds.push_back({events ? c->fd : -1, events, 0});  // -1: not polled (no POLLHUP spin)
      const auto limit = c->reserved ? reserved_idle : idle;
      wait_s =
          std::min(wait_s, std::chrono::duration<double>(c->last_request + limit - now).count());
    }
    if (backoff)
      wait_s = std::min(wait_s, std::chrono::duration<double>(backoff_until - now).count());
    const int timeout_ms = more ? 0 : static_cast<int>(std::max(0.0, wait_s) * 1000.0) + 1;
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[0].revents) break;
    now = SteadyClock::now();
    if (fds[1].revents & POLLIN) {
      std::uint64_t v;
      [[maybe_unused]] ssize_t n = ::read(done_fd_, &v, sizeof v);
      std::deque<Done> done;
      {
        std::lock_guard<std::mutex> lk(work_mu_);
        done.swap(done_);
      }
      for (Done& d : done)
        for (auto& c : clients)
          if (c->id == d.client) {
            c->out += d.reply + "\n";
            c->busy = false;
            c->last_request = now;
          }
    }
    const std::size_t polled = clients.size();
    if (fds[2].revents & POLLIN) {
      for (;;) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
          if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNABORTED)
            backoff_until = SteadyClock::now() + kAcceptBackoff;
          break;
        }
        auto c = std::make_unique<Client>();
        c->fd = fd;
        c->id = next_id++;
        c->last_request = now;
        const bool have = ReadPeerCredentials(fd, &c->peer);
        if (!have || !PeerAllowed(settings_, owner_, c->peer)) {
          ++unauthorized_;
          refuse(fd, "unauthorized",
                 "peer uid " + std::to_string(c->peer.uid) + " gid " + std::to_string(c->peer.gid) +
                     " is not allowed on this socket");
          continue;
        }
        std::size_t live = 0;
        for (const auto& o : clients) live += o->fd >= 0 ? 1 : 0;
        if (live >= kMaxControlClients + kReservedControlClients) {
          // Every slot is taken: the connection idle for longest (preferably one without a
          // request in progress) makes room, so idle connections cannot lock the operator out.
          Client* victim = nullptr;
          for (const auto& o : clients) {
            if (o->fd < 0 || o->last_request >= now) continue;  // not the ones accepted now
            if (!victim || (victim->busy && !o->busy) ||
                (victim->busy == o->busy && o->last_request < victim->last_request))
              victim = o.get();
          }
          if (!victim) {
            ++rejected_;
            refuse(fd, "rejected",
                   "too many clients (" + std::to_string(live) + " connected); try again later");
            continue;
          }
          ++evicted_;
          refuse(victim->fd, "rejected",
                 "closed to make room for a new connection (every slot was taken and this one "
                 "was idle for longest)");
          victim->fd = -1;
          --live;
        }
        c->reserved = live >= kMaxControlClients;
        clients.push_back(std::move(c));
      }
    }
    std::vector<bool> drop(clients.size(), false);
    more = false;
    for (std::size_t i = 0; i < clients.size(); ++i) {
      Client& c = *clients[i];
      if (c.fd < 0) {  // evicted (its fd is closed already)
        drop[i] = true;
        continue;
      }
      // Clients accepted in this turn were not polled yet.
      const short ev = i < polled ? fds[i + 3].revents : 0;
      if (ev & (POLLIN | POLLHUP | POLLERR)) {
        char buf[8192];
        while (c.in.size() < kMaxQueuedRequestBytes) {
          const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
          if (n > 0) {
            c.in.append(buf, static_cast<std::size_t>(n));
            continue;
          }
          if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) c.eof = true;
          break;
        }
      }
      // One request per client per turn (round-robin); none while one is at the worker.
      std::string line;
      if (!c.closing && !c.busy && next_line(c, &line)) {
        c.last_request = now;
        const std::string cmd = CommandOf(line);
        if (cmd.empty() || handler_.Urgent(cmd)) {
          c.out += HandleRequestLine(handler_, line, c.peer) + "\n";
        } else if (c.reserved) {
          const json req = json::parse(line, nullptr, false);
          c.out += ErrorLine(req.is_object() && req.contains("id") ? req["id"] : json(nullptr),
                             "rejected",
                             "cmd = \"" + cmd + "\": every regular slot (" +
                                 std::to_string(kMaxControlClients) +
                                 ") is taken; this reserved connection serves only the urgent "
                                 "commands (disarm, shutdown, status, stats)") +
                   "\n";
        } else {
          c.busy = true;
          {
            std::lock_guard<std::mutex> lk(work_mu_);
            jobs_.push_back({c.id, std::move(line), c.peer});
          }
          work_cv_.notify_one();
        }
      }
      more = more || (!c.busy && !c.closing && c.in.find('\n') != std::string::npos);
      if (!c.busy && !c.closing && c.eof && c.in.find('\n') == std::string::npos) c.closing = true;
      const auto limit = c.reserved ? reserved_idle : idle;
      if (!c.busy && !c.closing && now - c.last_request >= limit) {
        ++idle_closed_;
        c.out += ErrorLine(nullptr, "rejected",
                           "idle for " + FormatValue(std::chrono::duration<double>(limit).count()) +
                               " s without a request; closed") +
                 "\n";
        c.closing = true;
      }
      if (!flush(c) || c.out.size() > kMaxPendingOut) drop[i] = true;  // (a reply due is dropped)
      if (c.closing && c.out.empty() && !c.busy) drop[i] = true;
    }
    for (std::size_t i = clients.size(); i-- > 0;) {
      if (drop[i]) {
        if (clients[i]->fd >= 0) ::close(clients[i]->fd);
        clients.erase(clients.begin() + static_cast<long>(i));
      }
    }
  }
  for (auto& c : clients)
    if (c->fd >= 0) ::close(c->fd);
}

}  // namespace activeseat
