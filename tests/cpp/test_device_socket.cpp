// The control socket (device/control_server.hpp) with real AF_UNIX connections: framing, the
// SO_PEERCRED rule, malformed requests rejected without reaching the handler, oversized lines, the
// stale-socket rule, and a bounded fuzz run against the real daemon that must not crash it.
#include <grp.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/config_error.hpp"
#include "device/control_server.hpp"
#include "device/daemon.hpp"

namespace activeseat {
namespace {

using json = nlohmann::json;

// In a directory of this test (0750): a world-writable one such as /tmp would let another user
// squat the socket name (SocketDirectoryWarning).
std::string SocketPath(const std::string& name) {
  const std::string dir = "/tmp/as_sock_" + std::to_string(::getpid());
  ::mkdir(dir.c_str(), 0750);
  return dir + "/" + name;
}

// A client connection: send text, read reply lines.
class Conn {
 public:
  explicit Conn(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Conn() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool connected() const { return connected_; }
  void Send(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }
  // The next line ("" on EOF or 10 s without one); *eof set on EOF.
  std::string Line(bool* eof = nullptr) {
    if (eof) *eof = false;
    for (;;) {
      const auto nl = buf_.find('\n');
      if (nl != std::string::npos) {
        std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return l;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 10000) <= 0) return "";
      char b[4096];
      const ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n <= 0) {
        if (eof) *eof = true;
        return "";
      }
      buf_.append(b, static_cast<std::size_t>(n));
    }
  }
  json Request(const json& j) {
    Send(j.dump() + "\n");
    return json::parse(Line());
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string buf_;
};

// Records the commands that reached it.
class FakeHandler : public ControlHandler {
 public:
  json Handle(const std::string& cmd, const json& req, const PeerCredentials& peer) override {
    calls.push_back(cmd);
    last_uid = peer.uid;
    if (cmd == "echo") return {{"args", req}};
    if (cmd == "fail") throw ControlError("invalid_argument", "x = 3 (bad)");
    if (cmd == "boom") throw std::runtime_error("unexpected");
    throw ControlError("unknown_command", "cmd = \"" + cmd + "\"");
  }
  std::vector<std::string> calls;
  uid_t last_uid = 12345;
};

ControlSettings Settings(const std::string& name) {
  ControlSettings s;
  s.socket = SocketPath(name);
  return s;
}

TEST(DeviceSocket, RequestsAreAnsweredInOrderWithTheIdEchoed) {
  FakeHandler h;
  ControlServer server(Settings("order"), h);
  server.Start();
  struct stat st {};
  ASSERT_EQ(::stat(server.path().c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);
  Conn c(server.path());
  ASSERT_TRUE(c.connected());
  // Two requests in one write, a third split across writes.
  c.Send(R"({"id": 1, "cmd": "echo", "a": [1, 2]})"
         "\n"
         R"({"id": "two", "cmd": "fail"})"
         "\n");
  c.Send(R"({"cmd": "bo)");
  c.Send("om\"}\n");
  const json r1 = json::parse(c.Line());
  const json r2 = json::parse(c.Line());
  const json r3 = json::parse(c.Line());
  EXPECT_EQ(r1["id"], 1);
  EXPECT_EQ(r1["ok"], true);
  EXPECT_EQ(r1["result"]["args"]["a"], json({1, 2}));
  EXPECT_EQ(r2["id"], "two");
  EXPECT_EQ(r2["ok"], false);
  EXPECT_EQ(r2["error"]["code"], "invalid_argument");
  EXPECT_EQ(r2["error"]["message"], "x = 3 (bad)");
  EXPECT_TRUE(r3["id"].is_null());
  EXPECT_EQ(r3["error"]["code"], "internal");
  EXPECT_EQ(h.calls, (std::vector<std::string>{"echo", "fail", "boom"}));
  EXPECT_EQ(h.last_uid, ::getuid());
  // A second client at the same time.
  Conn d(server.path());
  EXPECT_EQ(d.Request({{"id", 7}, {"cmd", "echo"}})["id"], 7);
  EXPECT_EQ(c.Request({{"id", 8}, {"cmd", "echo"}})["id"], 8);
  server.Stop();
  EXPECT_NE(::access(server.path().c_str(), F_OK), 0);  // removed
}

TEST(DeviceSocket, MalformedRequestsAreRejectedAndNeverReachTheHandler) {
  FakeHandler h;
  ControlServer server(Settings("malformed"), h);
  server.Start();
  Conn c(server.path());
  for (const std::string bad :
       {"not json", "[1, 2]", "42", "\"cmd\"", "{}", R"({"cmd": 5})", R"({"id": 3, "cmd": null})",
        R"({"cmd": "echo")", "{\"cmd\":\"\xff\"}"}) {
    SCOPED_TRACE(bad);
    c.Send(bad + "\n");
    const json r = json::parse(c.Line());
    EXPECT_EQ(r["ok"], false);
    EXPECT_EQ(r["error"]["code"], "bad_request");
  }
  EXPECT_TRUE(h.calls.empty());
  EXPECT_EQ(c.Request({{"cmd", "echo"}})["ok"], true);  // the connection still works
  EXPECT_EQ(c.Request({{"cmd", "nope"}})["error"]["code"], "unknown_command");
}

TEST(DeviceSocket, ALineLongerThan64KiBIsRefusedAndTheConnectionClosed) {
  FakeHandler h;
  ControlServer server(Settings("long"), h);
  server.Start();
  Conn c(server.path());
  // Exactly 64 KiB is allowed.
  std::string ok = R"({"cmd": "echo", "pad": ")";
  ok += std::string(kMaxRequestLineBytes - ok.size() - 2, 'x') + "\"}";
  ASSERT_EQ(ok.size(), kMaxRequestLineBytes);
  c.Send(ok + "\n");
  EXPECT_EQ(json::parse(c.Line())["ok"], true);
  c.Send(std::string(kMaxRequestLineBytes + 1, ' ') + "\n");
  const json r = json::parse(c.Line());
  EXPECT_EQ(r["error"]["code"], "bad_request");
  bool eof = false;
  EXPECT_EQ(c.Line(&eof), "");
  EXPECT_TRUE(eof);
  // Without a newline at all.
  Conn d(server.path());
  d.Send(std::string(3 * kMaxRequestLineBytes, 'y'));
  EXPECT_EQ(json::parse(d.Line())["error"]["code"], "bad_request");
  EXPECT_EQ(h.calls.size(), 1u);
}

TEST(DeviceSocket, AnUnauthorisedPeerGetsOneErrorLineAndIsClosed) {
  FakeHandler h;
  ControlSettings s = Settings("unauth");
  s.allow_owner = false;  // the test process is the owner (and root in CI containers)
  s.allow_root = false;
  s.allowed_uids = {static_cast<std::int64_t>(::getuid()) + 4242};
  s.allowed_gids = {static_cast<std::int64_t>(::getgid()) + 4242};
  ControlServer server(s, h);
  server.Start();
  Conn c(server.path());
  ASSERT_TRUE(c.connected());
  c.Send(R"({"cmd": "echo"})"
         "\n");
  const json r = json::parse(c.Line());
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["error"]["code"], "unauthorized");
  bool eof = false;
  EXPECT_EQ(c.Line(&eof), "");
  EXPECT_TRUE(eof);
  EXPECT_TRUE(h.calls.empty());
  EXPECT_EQ(server.unauthorized(), 1u);
}

TEST(DeviceSocket, ThePeerRuleAllowsListedUidsAndGids) {
  ControlSettings s;
  s.allow_owner = false;
  s.allow_root = false;
  PeerCredentials p{1, 1000, 100};
  EXPECT_FALSE(PeerAllowed(s, 0, p));
  s.allowed_uids = {1000};
  EXPECT_TRUE(PeerAllowed(s, 0, p));
  s.allowed_uids = {};
  s.allowed_gids = {100};
  EXPECT_TRUE(PeerAllowed(s, 0, p));
  s.allowed_gids = {};
  s.allow_owner = true;
  EXPECT_TRUE(PeerAllowed(s, 1000, p));
  EXPECT_FALSE(PeerAllowed(s, 1001, p));
  s.allow_root = true;
  EXPECT_TRUE(PeerAllowed(s, 1001, PeerCredentials{1, 0, 0}));
  s.allow_root = false;
  EXPECT_FALSE(PeerAllowed(s, 1001, PeerCredentials{1, 0, 0}));
  // Listed uid with owner and root rules off, through a real connection.
  FakeHandler h;
  ControlSettings t = Settings("listed");
  t.allow_owner = false;
  t.allow_root = false;
  t.allowed_uids = {static_cast<std::int64_t>(::getuid())};
  ControlServer server(t, h);
  server.Start();
  Conn c(server.path());
  EXPECT_EQ(c.Request({{"cmd", "echo"}})["ok"], true);
}

TEST(DeviceSocket, TheGroupsOfThePeerProcessCountNotThoseOfItsAccount) {
  ControlSettings s;
  s.allow_owner = false;
  s.allow_root = false;
  s.allowed_gids = {4321};
  EXPECT_TRUE(PeerAllowed(s, 0, PeerCredentials{1, 1000, 1000, {17, 4321}}));
  EXPECT_TRUE(PeerAllowed(s, 0, PeerCredentials{1, 1000, 4321, {}}));  // the primary gid
  // A uid whose account may list 4321 but whose process does not hold it: refused.
  EXPECT_FALSE(PeerAllowed(s, 0, PeerCredentials{1, 1000, 1000, {17}}));
}

TEST(DeviceSocket, ReadPeerCredentialsReportsTheProcessGroups) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv), 0);
  PeerCredentials p;
  ASSERT_TRUE(ReadPeerCredentials(sv[0], &p));
  ::close(sv[0]);
  ::close(sv[1]);
  // Independent reference: getgroups(2) of this process.
  std::vector<gid_t> mine(static_cast<std::size_t>(std::max(0, ::getgroups(0, nullptr))));
  ASSERT_EQ(::getgroups(static_cast<int>(mine.size()), mine.data()), static_cast<int>(mine.size()));
  std::sort(mine.begin(), mine.end());
  std::sort(p.groups.begin(), p.groups.end());
  EXPECT_EQ(p.pid, ::getpid());
  EXPECT_EQ(p.uid, ::getuid());
  EXPECT_EQ(p.groups, mine);
}

// A child process that drops to the supplementary groups `groups` (root only) connects to `path`
// and sends one echo: 0 if it was served, 1 if refused, 2 on other errors.
int ChildWithGroups(const std::string& path, const std::vector<gid_t>& groups) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgroups(groups.size(), groups.data()) != 0) ::_exit(2);
    Conn c(path);
    if (!c.connected()) ::_exit(2);
    c.Send("{\"cmd\":\"echo\"}\n");
    const json r = json::parse(c.Line(), nullptr, false);
    ::_exit(r.is_object() && r.value("ok", false) ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 3;
}

TEST(DeviceSocket, AllowedGidsAreCheckedAgainstThePeerProcessGroups) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (setgroups in a child process)";
  FakeHandler h;
  ControlSettings s = Settings("groups");
  s.allow_owner = false;
  s.allow_root = false;
  s.allowed_gids = {4321};
  ControlServer server(s, h);
  server.Start();
  EXPECT_EQ(ChildWithGroups(server.path(), {4321}), 0);
  EXPECT_EQ(ChildWithGroups(server.path(), {4322}), 1);
  EXPECT_EQ(server.unauthorized(), 1u);
}

TEST(DeviceSocket, WhenEverySlotIsTakenTheLongestIdleConnectionMakesRoom) {
  FakeHandler h;
  ControlServer server(Settings("cap"), h);
  server.Start();
  std::vector<std::unique_ptr<Conn>> conns;
  for (std::size_t i = 0; i < kMaxControlClients; ++i) {
    conns.push_back(std::make_unique<Conn>(server.path()));
    ASSERT_TRUE(conns.back()->connected());
    ASSERT_EQ(conns.back()->Request({{"cmd", "echo"}})["ok"], true) << i;  // served
  }
  // The reserved connections serve only urgent commands.
  for (std::size_t i = 0; i < kReservedControlClients; ++i) {
    conns.push_back(std::make_unique<Conn>(server.path()));
    const json r = conns.back()->Request({{"cmd", "echo"}, {"id", 7}});
    EXPECT_EQ(r["error"]["code"], "rejected") << r;
    EXPECT_EQ(r["id"], 7);
  }
  usleep(20000);
  // One more: the first connection (idle for longest) gets one "rejected" line and is closed.
  Conn extra(server.path());
  ASSERT_TRUE(extra.connected());
  const json first = json::parse(conns.front()->Line());
  EXPECT_EQ(first["error"]["code"], "rejected") << first;
  bool eof = false;
  EXPECT_EQ(conns.front()->Line(&eof), "");
  EXPECT_TRUE(eof);
  EXPECT_EQ(server.evicted(), 1u);
  EXPECT_EQ(server.rejected(), 0u);
  // The new one is served (an urgent command; it holds a reserved slot).
  EXPECT_EQ(extra.Request({{"cmd", ""}})["error"]["code"], "unknown_command");
}

// Sleeps `slow_s` in "slow" (a command that waits for a device); "urgent" returns at once.
class SlowHandler : public ControlHandler {
 public:
  json Handle(const std::string& cmd, const json&, const PeerCredentials&) override {
    if (cmd == "slow") std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return {{"cmd", cmd}};
  }
  bool Urgent(const std::string& cmd) const override { return cmd == "urgent"; }
};

TEST(DeviceSocket, QueuedSlowCommandsDoNotDelayAnUrgentOne) {
  SlowHandler h;
  ControlServer server(Settings("slow"), h);
  server.Start();
  Conn a(server.path()), b(server.path());
  std::string burst;
  for (int i = 0; i < 30; ++i) burst += "{\"cmd\":\"slow\"}\n";
  a.Send(burst);  // 30 × 0.3 s = 9 s of work if done in a row
  usleep(50000);
  const auto t0 = std::chrono::steady_clock::now();
  const json r = b.Request({{"cmd", "urgent"}});
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("urgent request behind 30 queued slow ones: %.1f ms\n", dt * 1e3);
  EXPECT_EQ(r["result"]["cmd"], "urgent");
  EXPECT_LE(dt, 1.0);
  // Round-robin: b's slow request waits for at most the one of a's in progress.
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_EQ(b.Request({{"cmd", "slow"}})["result"]["cmd"], "slow");
  const double dt1 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("b's slow request behind a's queue: %.2f s\n", dt1);
  EXPECT_LE(dt1, 3.0);  // far less than a's 9 s
}

TEST(DeviceSocket, AStaleSocketIsReplacedButALiveOneIsRefused) {
  FakeHandler h;
  const ControlSettings s = Settings("stale");
  {  // A stale socket file: bound, then its owner is gone.
    ::unlink(s.socket.c_str());
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", s.socket.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ::close(fd);
    ASSERT_EQ(::access(s.socket.c_str(), F_OK), 0);
  }
  ControlServer first(s, h);
  first.Start();  // removes the stale file
  Conn c(first.path());
  EXPECT_EQ(c.Request({{"cmd", "echo"}})["ok"], true);
  ControlServer second(s, h);
  try {
    second.Start();
    ADD_FAILURE() << "a second server started on a live socket";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "control.socket");
    EXPECT_NE(std::string(e.what()).find("another daemon"), std::string::npos);
  }
  EXPECT_EQ(c.Request({{"cmd", "echo"}})["ok"], true);  // the first one is untouched
  // A regular file at the path is never removed.
  const std::string f = SocketPath("regular");
  std::FILE* fp = std::fopen(f.c_str(), "w");
  std::fclose(fp);
  ControlSettings r;
  r.socket = f;
  ControlServer third(r, h);
  EXPECT_THROW(third.Start(), ConfigError);
  EXPECT_EQ(::access(f.c_str(), F_OK), 0);
  std::remove(f.c_str());
}

// Issue 18 item 10: the socket's directory (default /run/activeseat) is created 0750 when it is
// missing; a path whose directory cannot be one is a clear error naming control.socket.
TEST(DeviceSocket, AMissingSocketDirectoryIsCreated0750) {
  FakeHandler h;
  const std::string dir = SocketPath("made_here");
  ::rmdir(dir.c_str());
  ASSERT_NE(::access(dir.c_str(), F_OK), 0);
  ControlSettings s;
  s.socket = dir + "/activeseatd.sock";
  const mode_t old = ::umask(0);  // the mode must not depend on the umask
  ControlServer server(s, h);
  server.Start();
  ::umask(old);
  struct stat st {};
  ASSERT_EQ(::stat(dir.c_str(), &st), 0);
  EXPECT_TRUE(S_ISDIR(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0750u);
  EXPECT_EQ(st.st_uid, ::getuid());
  Conn c(server.path());
  ASSERT_TRUE(c.connected());
  EXPECT_EQ(c.Request({{"cmd", "echo"}})["ok"], true);
  EXPECT_EQ(SocketDirectoryWarning(server.path()), "");
  server.Stop();
  EXPECT_EQ(::rmdir(dir.c_str()), 0);
}

TEST(DeviceSocket, ASocketDirectoryThatCannotBeCreatedIsAClearError) {
  FakeHandler h;
  const std::string file = SocketPath("a_file");
  std::FILE* fp = std::fopen(file.c_str(), "w");
  ASSERT_NE(fp, nullptr);
  std::fclose(fp);
  for (const std::string& path : {file + "/s.sock", file + "/sub/s.sock"}) {
    ControlSettings s;
    s.socket = path;
    ControlServer server(s, h);
    try {
      server.Start();
      ADD_FAILURE() << "started on " << path;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.field(), "control.socket");
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_TRUE(what.find("not a directory") != std::string::npos ||
                  what.find("cannot create its directory") != std::string::npos)
          << what;
    }
  }
  std::remove(file.c_str());
}

TEST(DeviceSocket, AWorldWritableSocketDirectoryGetsASquattingWarning) {
  const std::string dir = SocketPath("open_dir");
  ::mkdir(dir.c_str(), 0750);
  ::chmod(dir.c_str(), 01777);  // like /tmp
  const std::string w = SocketDirectoryWarning(dir + "/s.sock");
  EXPECT_NE(w.find(dir), std::string::npos) << w;
  EXPECT_NE(w.find("writable by every user"), std::string::npos) << w;
  ::chmod(dir.c_str(), 0750);
  EXPECT_EQ(SocketDirectoryWarning(dir + "/s.sock"), "");
  ::rmdir(dir.c_str());
}

// The real daemon (sim backend, in-process, real time) under random and mutated requests.
TEST(DeviceSocket, FuzzedRequestsDoNotCrashOrStopTheDaemon) {
  const std::string dir = "/tmp/as_fuzz_" + std::to_string(::getpid());
  ::mkdir(dir.c_str(), 0755);
  const std::string toml =
      "backend = \"sim\"\ncontroller_file = \"" + std::string(ACTIVESEAT_DATA_DIR) +
      "/controllers/default.toml\"\n[rt]\npriority = 0\n[control]\nsocket = \"" + dir +
      "/activeseatd.sock\"\n[log]\ndir = \"" + dir + "\"\n";
  const DaemonConfig cfg = ParseDaemonConfig(toml, "fuzz.toml", dir);
  DaemonOptions opt;
  opt.prepare_realtime = false;
  std::FILE* events = std::tmpfile();
  opt.events = events;
  Daemon d(cfg, opt);
  int rc = -1;
  std::thread t([&] { rc = d.Run(-1); });
  auto conn = std::make_unique<Conn>(cfg.control.socket);
  for (int i = 0; i < 500 && !conn->connected(); ++i) {
    usleep(10000);
    conn = std::make_unique<Conn>(cfg.control.socket);
  }
  ASSERT_TRUE(conn->connected());
  Conn& c = *conn;
  const std::uint64_t cycle0 = c.Request({{"cmd", "status"}})["result"]["cycle"];
  std::mt19937 rng(12345);
  // Mutations of valid requests (shutdown and start_log are left out: they act on the machine).
  const std::vector<std::string> seeds = {
      R"({"id": 1, "cmd": "status"})",
      R"({"id": 2, "cmd": "stats"})",
      R"({"id": 3, "cmd": "arm"})",
      R"({"id": 4, "cmd": "disarm"})",
      R"({"id": 5, "cmd": "reset"})",
      R"({"id": 6, "cmd": "stop_log"})",
      R"({"cmd": "load_controller", "path": "/nonexistent/c.toml"})",
      R"({"cmd": "start_excitation", "excitation": "sine:2:1.5", "duration_s": 3})",
      R"({"cmd": "stop_excitation"})"};
  const std::string alphabet = "{}[]\":,0123456789.-+eE truefalsnul\\\n\x01\xc3\xa9";
  int replies = 0;
  for (int i = 0; i < 1500; ++i) {
    std::string s;
    if (i % 3 == 0) {  // random bytes
      const int n = static_cast<int>(rng() % 80);
      for (int k = 0; k < n; ++k) s += static_cast<char>(rng() % 256);
    } else {  // mutated seed
      s = seeds[rng() % seeds.size()];
      const int m = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < m && !s.empty(); ++k) {
        const std::size_t pos = rng() % s.size();
        switch (rng() % 3) {
          case 0:
            s[pos] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            s.erase(pos, 1);
            break;
          default:
            s.insert(pos, 1, alphabet[rng() % alphabet.size()]);
        }
      }
    }
    // One line per request: drop embedded newlines (they would make several requests).
    std::string line;
    for (char ch : s)
      if (ch != '\n') line += ch;
    if (line.find("shutdown") != std::string::npos || line.find("start_log") != std::string::npos)
      continue;
    c.Send(line + "\n");
    const std::string reply = c.Line();
    ASSERT_FALSE(reply.empty()) << "no reply to: " << line;
    const json r = json::parse(reply, nullptr, false);
    ASSERT_FALSE(r.is_discarded()) << reply;
    ASSERT_TRUE(r.contains("ok"));
    if (!r["ok"].get<bool>()) {
      const std::string code = r["error"]["code"];
      EXPECT_TRUE(code == "bad_request" || code == "unknown_command" ||
                  code == "invalid_argument" || code == "rejected")
          << reply;
    }
    ++replies;
  }
  EXPECT_GT(replies, 1000);
  // Still alive: the loop advances and the socket answers.
  usleep(50000);
  const json st = c.Request({{"cmd", "status"}});
  EXPECT_EQ(st["ok"], true);
  EXPECT_GT(st["result"]["cycle"].get<std::uint64_t>(), cycle0);
  d.RequestShutdown();
  t.join();
  EXPECT_EQ(rc, kDaemonOk);
  std::fclose(events);
}

}  // namespace
}  // namespace activeseat
