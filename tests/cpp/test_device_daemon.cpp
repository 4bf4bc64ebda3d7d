// The rig daemon: in-process (sim backend, real time) for the commands of the contract, and as a
// real process (activeseatd with the udp backend against activeseat-virtual-rig on 127.0.0.1)
// for the closed loop, SIGTERM, SIGKILL and configuration errors. No timing is asserted; timeouts
// only stop a hung test. These loops run on CLOCK_MONOTONIC without SCHED_FIFO, on a machine that
// may be loaded: their overrun and staleness budgets and the rig watchdogs are set far above any
// scheduling stall (seconds, not the default tens of ms), waits poll with a deadline instead of
// sleeping (the daemon's cycles for the sim plant's time, its new samples for the box's), and
// gaps are reported, not asserted. The budgets themselves are tested deterministically
// (test_device_supervisor.cpp; test_device_rt_loop.cpp on the FakeClock).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "controller_files/controller_file.hpp"
#include "device/controller_slot.hpp"
#include "device/daemon.hpp"
#include "device/udp_frame.hpp"
#include "device_test_process.hpp"

namespace activeseat {
namespace {

using json = nlohmann::json;
const std::string kData = ACTIVESEAT_DATA_DIR;
const std::string kController = kData + "/controllers/default.toml";

std::string TempDir(const std::string& name) {
  const std::string d = "/tmp/as_daemon_" + std::to_string(::getpid()) + "_" + name;
  ::mkdir(d.c_str(), 0755);
  return d;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// One client connection (JSON lines).
class Client {
 public:
  explicit Client(const std::string& path) {
    for (int i = 0; i < 1000; ++i) {  // the daemon may still be starting
      fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      sockaddr_un a{};
      a.sun_family = AF_UNIX;
      std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
      if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return;
      ::close(fd_);
      fd_ = -1;
      usleep(10000);
    }
  }
  ~Client() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  json Call(const json& req) {
    const std::string s = req.dump() + "\n";
    if (::send(fd_, s.data(), s.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(s.size()))
      return json();
    for (;;) {
      const auto nl = buf_.find('\n');
      if (nl != std::string::npos) {
        const std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return json::parse(l, nullptr, false);
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20000) <= 0) return json();
      char b[8192];
      const ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n <= 0) return json();
      buf_.append(b, static_cast<std::size_t>(n));
    }
  }
  json Cmd(const std::string& cmd) { return Call({{"cmd", cmd}}); }

 private:
  int fd_ = -1;
  std::string buf_;
};

// Polls `cmd` (status or stats) until `done(result)` holds; false after `timeout_s` (only stops
// a hung test).
template <typename Pred>
bool WaitReply(Client& c, const std::string& cmd, Pred done, double timeout_s = 20.0) {
  const int polls = static_cast<int>(timeout_s / 0.005);
  for (int i = 0; i < polls; ++i) {
    const json r = c.Cmd(cmd);
    if (r.is_object() && r["result"].is_object() && done(r["result"])) return true;
    usleep(5000);
  }
  return false;
}

template <typename Pred>
bool WaitStatus(Client& c, Pred done) {
  return WaitReply(c, "status", done);
}

// Waits until the daemon's state is `state`.
bool WaitState(Client& c, const std::string& state) {
  return WaitStatus(c, [&](const json& r) { return r["state"] == state; });
}

// The RT loop's cycle count (status), or 0 if the daemon did not answer.
std::uint64_t Cycle(Client& c) {
  const json r = c.Cmd("status");
  return r.is_object() && r["result"]["cycle"].is_number()
             ? r["result"]["cycle"].get<std::uint64_t>()
             : 0;
}

// Waits until the RT loop has run `n` more cycles: plant time (sim backend) or a lower bound of
// the box's time (udp), unlike a sleep, which a loaded machine may spend without the loop
// running.
bool WaitCycles(Client& c, std::uint64_t n) {
  const std::uint64_t until = Cycle(c) + n;
  return WaitStatus(c, [&](const json& r) { return r["cycle"].get<std::uint64_t>() >= until; });
}

// New samples the daemon has taken from its backend (stats: the cycles without a stale read or
// a read error); each is a distinct sample of the device, so on the udp backend n more of them
// are at least n periods of the box's own clock. (The daemon's cycles are not: a box starved of
// CPU skips slots, so its time falls behind, while the daemon's reads time out and count on.)
std::uint64_t NewSamples(const json& stats) {
  return stats["cycles"].get<std::uint64_t>() - stats["no_new_sample"].get<std::uint64_t>() -
         stats["read_errors"].get<std::uint64_t>();
}
bool WaitNewSamples(Client& c, std::uint64_t n) {
  const json r = c.Cmd("stats");
  if (!r.is_object() || !r["result"].is_object()) return false;
  const std::uint64_t until = NewSamples(r["result"]) + n;
  return WaitReply(c, "stats", [&](const json& st) { return NewSamples(st) >= until; });
}

// Overrun budgets far above any scheduling stall (the defaults, 2 consecutive overruns or 10
// missed cycles per 500, latch kFaultOverrun after a stall of ~22 ms).
const std::string kStallTolerantBudgets =
    "max_consecutive_overruns = 1000000\nmax_overruns_per_window = 1000000\n";

// `log_extra` goes into [log]; `supervisor_extra` into [supervisor].
std::string SimConfig(const std::string& dir, const std::string& log_extra = "",
                      const std::string& supervisor_extra = "") {
  return "backend = \"sim\"\ncontroller_file = \"" + kController +
         "\"\n[sim]\nsine_hz = 2\nsine_amplitude_m = 0.004\n[rt]\npriority = 0\n"
         "allow_non_rt = true\n[control]\nsocket = \"" +
         dir + "/activeseatd.sock\"\ncontroller_dir = \"" + dir + "\"\n[log]\ndir = \"" + dir +
         "\"\n" + log_extra + "[supervisor]\n" + kStallTolerantBudgets + supervisor_extra;
}

struct Columns {
  json meta;
  std::map<std::string, std::vector<double>> col;
};

Columns ReadH5(const std::string& path) {
  Columns c;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return c;
  const hid_t a = H5Aopen(f, "metadata", H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  std::string s(H5Tget_size(t), '\0');
  H5Aread(a, t, s.data());
  H5Tclose(t);
  H5Aclose(a);
  c.meta = json::parse(s.substr(0, s.find('\0')));
  for (const char* n :
       {"cycle", "sequence", "deformation", "supervisor_state", "faults", "command", "drive_enable",
        "latched_faults", "platform_displacement", "latency_ns", "ramp_gain"}) {
    const hid_t d = H5Dopen2(f, (std::string("/signals/") + n).c_str(), H5P_DEFAULT);
    const hid_t sp = H5Dget_space(d);
    hsize_t dims[1] = {0};
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    std::vector<double> v(dims[0]);
    if (dims[0]) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    c.col[n] = v;
    H5Sclose(sp);
    H5Dclose(d);
  }
  H5Fclose(f);
  return c;
}

// The daemon on a thread of this process.
class InProcess {
 public:
  explicit InProcess(const std::string& toml) {
    cfg_ = ParseDaemonConfig(toml, "test.toml", "/");
    DaemonOptions opt;
    opt.prepare_realtime = false;
    events_ = std::tmpfile();
    opt.events = events_;
    d_ = std::make_unique<Daemon>(cfg_, opt);
    t_ = std::thread([this] { rc_ = d_->Run(-1); });
  }
  ~InProcess() {
    Stop();
    std::fclose(events_);
  }
  int Stop() {
    if (t_.joinable()) {
      d_->RequestShutdown();
      t_.join();
    }
    return rc_;
  }
  const DaemonConfig& cfg() const { return cfg_; }
  std::string events() {
    std::fflush(events_);
    std::rewind(events_);
    std::string s;
    char b[4096];
    std::size_t n;
    while ((n = std::fread(b, 1, sizeof b, events_)) > 0) s.append(b, n);
    return s;
  }

 private:
  DaemonConfig cfg_;
  std::FILE* events_ = nullptr;
  std::unique_ptr<Daemon> d_;
  std::thread t_;
  int rc_ = -1;
};

TEST(DeviceDaemon, StatusStatsAndTheSupervisorCommands) {
  const std::string dir = TempDir("cmds");
  InProcess d(SimConfig(dir));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  const json st = c.Call({{"id", "s1"}, {"cmd", "status"}});
  ASSERT_EQ(st["ok"], true) << st;
  EXPECT_EQ(st["id"], "s1");
  const json& r = st["result"];
  EXPECT_EQ(r["state"], "idle");
  EXPECT_EQ(r["backend"], "sim");
  EXPECT_EQ(r["controller"]["path"], kController);
  EXPECT_EQ(r["controller"]["name"], "adaptive_weighted");
  EXPECT_EQ(r["logging"]["active"], false);
  EXPECT_TRUE(r["logging"]["path"].is_null());
  EXPECT_EQ(r["excitation"]["active"], false);
  EXPECT_EQ(r["pid"], static_cast<long>(::getpid()));
  EXPECT_TRUE(r["faults"].is_array());
  for (const char* k : {"cycle", "uptime_s", "version"}) EXPECT_TRUE(r.contains(k)) << k;

  // disarm while idle is accepted and changes nothing (the supervisor's idempotent requests);
  // reset without a latched fault is refused.
  const json dis = c.Cmd("disarm");
  EXPECT_EQ(dis["ok"], true);
  EXPECT_EQ(dis["result"]["state"], "idle");
  const json rst = c.Cmd("reset");
  EXPECT_EQ(rst["error"]["code"], "rejected");
  EXPECT_NE(rst["error"]["message"].get<std::string>().find("state idle"), std::string::npos);
  EXPECT_EQ(c.Cmd("status")["result"]["state"], "idle");
  // arm: the reply reflects the loop having taken it.
  const json arm = c.Cmd("arm");
  ASSERT_EQ(arm["ok"], true) << arm;
  EXPECT_EQ(arm["result"]["state"], "armed");
  EXPECT_TRUE(WaitState(c, "running"));
  EXPECT_EQ(c.Cmd("arm")["result"]["state"], "running");  // already running: no change
  // load_controller is refused unless idle.
  const json lc = c.Call({{"cmd", "load_controller"}, {"path", kController}});
  EXPECT_EQ(lc["error"]["code"], "rejected");
  const json dis2 = c.Cmd("disarm");
  ASSERT_EQ(dis2["ok"], true);
  EXPECT_EQ(dis2["result"]["state"], "disarming");
  EXPECT_TRUE(WaitState(c, "idle"));
  const json stats = c.Cmd("stats");
  ASSERT_EQ(stats["ok"], true);
  for (const char* k : {"cycles", "overrun_events", "missed_cycles", "no_new_sample", "read_errors",
                        "write_errors", "log_overflows", "max_latency_ns", "max_exec_ns"})
    EXPECT_TRUE(stats["result"][k].is_number_integer()) << k;
  EXPECT_EQ(stats["result"]["jitter_histogram"]["counts"].size(), 64u);
  EXPECT_GT(stats["result"]["cycles"].get<std::uint64_t>(), 0u);
  // The histogram against independent counts: the rows of a log written meanwhile (a lower
  // bound of the records drained in between) and the RT loop's own cycle counter (status, an
  // upper bound: the writer cannot have drained more records than the loop produced).
  auto histogram_sum = [](const json& st) {
    std::uint64_t sum = 0;
    for (const auto& n : st["result"]["jitter_histogram"]["counts"]) sum += n.get<std::uint64_t>();
    return sum;
  };
  const std::uint64_t before = histogram_sum(stats);
  const std::string csv = dir + "/h.csv";
  ASSERT_EQ(c.Call({{"cmd", "start_log"}, {"path", "h.csv"}})["ok"], true);
  usleep(200000);
  ASSERT_EQ(c.Cmd("stop_log")["ok"], true);
  const std::uint64_t after = histogram_sum(c.Cmd("stats"));
  const std::uint64_t loop_cycles = c.Cmd("status")["result"]["cycle"];
  std::ifstream in(csv);
  std::string line;
  std::uint64_t rows = 0;
  while (std::getline(in, line))
    if (line.rfind("#", 0) != 0 && line.rfind("time,", 0) != 0) ++rows;
  EXPECT_GT(rows, 0u);
  EXPECT_GE(after - before, rows);
  EXPECT_LE(after, loop_cycles);
  EXPECT_LE(stats["result"]["latency_ns"]["p50"].get<std::int64_t>(),
            stats["result"]["latency_ns"]["p99"].get<std::int64_t>());
  EXPECT_EQ(c.Cmd("bogus")["error"]["code"], "unknown_command");
  EXPECT_EQ(c.Call({{"cmd", "load_controller"}})["error"]["code"], "bad_request");
  EXPECT_EQ(d.Stop(), kDaemonOk);
  // Every accepted state change is in the event log with the peer's uid.
  const std::string ev = d.events();
  EXPECT_NE(ev.find("arm -> armed (uid " + std::to_string(::getuid())), std::string::npos) << ev;
  EXPECT_NE(ev.find("disarm -> disarming"), std::string::npos) << ev;
}

TEST(DeviceDaemon, ALoadFailureLeavesTheOldControllerAndTheLoopRunning) {
  const std::string dir = TempDir("load");
  // Three bad files: unreadable, not a controller file, another sample time.
  const std::string garbage = dir + "/garbage.toml";
  WriteFile(garbage, "this = [is not\n");
  std::string text = ReadFile(kController);
  const std::string fast = dir + "/fast.toml";
  {
    ControllerFile f = LoadControllerFile(kController);
    f.controller.sample_time_s = 0.001;
    f.controller.rate_filter_hz = std::min(f.controller.rate_filter_hz, 400.0);
    SaveControllerFile(f, fast);
  }
  InProcess d(SimConfig(dir));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  for (const std::string& bad : {dir + "/missing.toml", garbage, fast}) {
    SCOPED_TRACE(bad);
    const std::uint64_t before = c.Cmd("status")["result"]["cycle"];
    const json r = c.Call({{"cmd", "load_controller"}, {"path", bad}});
    EXPECT_EQ(r["ok"], false);
    EXPECT_EQ(r["error"]["code"], "invalid_argument") << r;
    EXPECT_NE(r["error"]["message"].get<std::string>().find(bad), std::string::npos) << r;
    // The loop runs on.
    EXPECT_TRUE(WaitStatus(c, [&](const json& st) { return st["cycle"] > before; }));
    const json st = c.Cmd("status")["result"];
    EXPECT_EQ(st["controller"]["path"], kController);
    EXPECT_EQ(st["state"], "idle");
  }
  EXPECT_NE(c.Call({{"cmd", "load_controller"}, {"path", fast}})["error"]["message"]
                .get<std::string>()
                .find("sample_time_s"),
            std::string::npos);
  // The old controller still drives: arming works and reaches running.
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  EXPECT_TRUE(WaitState(c, "running"));
  ASSERT_EQ(c.Cmd("disarm")["ok"], true);
  EXPECT_TRUE(WaitState(c, "idle"));
  // A valid file (a copy with another name and a fixed ρ) is taken over.
  const std::string fixed = dir + "/fixed.toml";
  {
    ControllerFile f = LoadControllerFile(kController);
    f.controller.adaptive_rho = false;
    SaveControllerFile(f, fixed);
  }
  const json ok = c.Call({{"cmd", "load_controller"}, {"path", fixed}});
  ASSERT_EQ(ok["ok"], true) << ok;
  EXPECT_EQ(ok["result"]["name"], "fixed_weight");
  EXPECT_EQ(c.Cmd("status")["result"]["controller"]["path"], fixed);
  EXPECT_EQ(d.Stop(), kDaemonOk);
  const std::string ev = d.events();
  EXPECT_NE(ev.find("load_controller failed, the old controller keeps running"), std::string::npos);
  (void)text;
}

TEST(DeviceDaemon, StartAndStopLogWriteACompleteFile) {
  const std::string dir = TempDir("log");
  InProcess d(SimConfig(dir));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.Cmd("stop_log")["error"]["code"], "rejected");
  EXPECT_EQ(c.Call({{"cmd", "start_log"}, {"format", "xml"}})["error"]["code"], "invalid_argument");
  EXPECT_EQ(c.Call({{"cmd", "start_log"}, {"path", dir + "/no/such/dir/x.h5"}})["error"]["code"],
            "invalid_argument");
  const json s = c.Call({{"cmd", "start_log"}, {"path", "a.csv"}});
  ASSERT_EQ(s["ok"], true) << s;
  EXPECT_EQ(s["result"]["path"], dir + "/a.csv");
  EXPECT_EQ(c.Cmd("start_log")["error"]["code"], "rejected");  // one at a time
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  ASSERT_TRUE(WaitCycles(c, 150));  // 0.3 s of loop time, each cycle logged
  const json st = c.Cmd("status")["result"]["logging"];
  EXPECT_EQ(st["active"], true);
  EXPECT_EQ(st["path"], dir + "/a.csv");
  const json stop = c.Cmd("stop_log");
  ASSERT_EQ(stop["ok"], true);
  const std::uint64_t records = stop["result"]["records"];
  EXPECT_GT(records, 50u);
  EXPECT_EQ(stop["result"]["overflows"], 0);
  // Complete when the reply came: metadata lines, header, `records` rows.
  std::ifstream in(dir + "/a.csv");
  std::string line;
  std::uint64_t rows = 0;
  bool header = false, has_events = false;
  while (std::getline(in, line)) {
    if (line.rfind("# events = ", 0) == 0)
      has_events = line.find("arm -> armed") != std::string::npos;
    if (line.rfind("#", 0) == 0) continue;
    if (!header) {
      header = true;
      EXPECT_EQ(line.rfind("time,deformation,", 0), 0u);
      continue;
    }
    ++rows;
  }
  EXPECT_EQ(rows, records);
  EXPECT_TRUE(has_events);
  EXPECT_EQ(stop["result"].value("ok", true), true);
  EXPECT_EQ(c.Cmd("status")["result"]["logging"]["ok"], true);
  // An existing path is refused, naming it; the file is untouched.
  const json again = c.Call({{"cmd", "start_log"}, {"path", "a.csv"}});
  EXPECT_EQ(again["error"]["code"], "invalid_argument") << again;
  EXPECT_NE(again["error"]["message"].get<std::string>().find(dir + "/a.csv"), std::string::npos);
  EXPECT_EQ(c.Cmd("status")["result"]["logging"]["active"], false);
  // Default paths: <log_dir>/activeseat-<UTC with ms>-<counter>.h5, distinct for logs started
  // back to back (within one second), and each a complete file of its own.
  std::vector<std::string> paths;
  for (int i = 0; i < 3; ++i) {
    const json s2 = c.Cmd("start_log");
    ASSERT_EQ(s2["ok"], true) << s2;
    const std::string p = s2["result"]["path"];
    EXPECT_TRUE(
        std::regex_match(p, std::regex(dir + "/activeseat-\\d{8}T\\d{6}\\.\\d{3}Z-\\d+\\.h5")))
        << p;
    usleep(20000);
    ASSERT_EQ(c.Cmd("stop_log")["ok"], true);
    paths.push_back(p);
  }
  EXPECT_NE(paths[0], paths[1]);
  EXPECT_NE(paths[1], paths[2]);
  for (const std::string& p : paths) EXPECT_EQ(ReadH5(p).meta["complete"], true) << p;
  EXPECT_EQ(d.Stop(), kDaemonOk);
}

// The rows of a log after `from`: a ramp down — disarming with a non-increasing ramp gain, then
// idle with the drive disabled and 0 V in the last row.
void ExpectRampDownAtTheEnd(const Columns& col, std::size_t from) {
  const auto& state = col.col.at("supervisor_state");
  const auto& gain = col.col.at("ramp_gain");
  ASSERT_GT(state.size(), from);
  std::size_t disarming = 0;
  for (std::size_t i = from; i + 1 < state.size(); ++i) {
    if (state[i] == static_cast<int>(SupervisorState::kDisarming)) {
      ++disarming;
      EXPECT_LE(gain[i + 1], gain[i]) << "row " << i;
    }
  }
  EXPECT_GT(disarming, 1u);  // a ramp, not a cut
  EXPECT_EQ(state.back(), static_cast<int>(SupervisorState::kIdle));
  EXPECT_EQ(col.col.at("drive_enable").back(), 0.0);
  EXPECT_EQ(col.col.at("command").back(), 0.0);
}

TEST(DeviceDaemon, ShutdownWhileDisarmingStillRampsDownToIdle) {
  const std::string dir = TempDir("shutdown_disarming");
  InProcess d(SimConfig(dir, "", "ramp_s = 0.4\n"));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.Call({{"cmd", "start_log"}, {"path", "l.h5"}})["ok"], true);
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  EXPECT_TRUE(WaitState(c, "running"));
  const json dis = c.Cmd("disarm");
  ASSERT_EQ(dis["result"]["state"], "disarming") << dis;
  // Shutdown at once, mid-ramp; an arm that races it is refused or loses.
  const json r = c.Cmd("shutdown");
  EXPECT_EQ(r["ok"], true);
  const json arm = c.Cmd("arm");
  EXPECT_NE(arm["ok"], true) << arm;
  EXPECT_EQ(d.Stop(), kDaemonOk);
  ExpectRampDownAtTheEnd(ReadH5(dir + "/l.h5"), 0);
}

TEST(DeviceDaemon, StopExcitationIsRefusedOnceShutdownIsRequested) {
  const std::string dir = TempDir("shutdown_exc");
  InProcess d(SimConfig(dir, "", "ramp_s = 0.4\n"));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.Call({{"cmd", "start_excitation"}, {"excitation", "sine:1:0.001"}})["ok"], true);
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  EXPECT_TRUE(WaitState(c, "running"));
  ASSERT_EQ(c.Cmd("shutdown")["ok"], true);
  // The ramp takes 0.4 s; until the server stops, backend commands are refused, never run.
  const json r = c.Cmd("stop_excitation");
  if (r.is_object()) {
    EXPECT_EQ(r["ok"], false) << r;
    EXPECT_EQ(r["error"]["code"], "rejected") << r;
  }
  EXPECT_EQ(d.Stop(), kDaemonOk);
}

TEST(DeviceDaemon, LoadControllerRefusesAFifoAndAnOversizedFile) {
  const std::string dir = TempDir("fifo");
  const std::string fifo = dir + "/ctl.fifo";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string big = dir + "/big.toml";
  WriteFile(big, std::string((1 << 20) + 1, '#'));
  InProcess d(SimConfig(dir));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  for (const std::string& bad : {fifo, big, dir}) {
    SCOPED_TRACE(bad);
    const json r = c.Call({{"cmd", "load_controller"}, {"path", bad}});  // returns, no hang
    EXPECT_EQ(r["error"]["code"], "invalid_argument") << r;
    EXPECT_NE(r["error"]["message"].get<std::string>().find(bad), std::string::npos) << r;
  }
  EXPECT_EQ(c.Cmd("status")["result"]["controller"]["path"], kController);
  EXPECT_EQ(d.Stop(), kDaemonOk);  // Shutdown's join does not hang on the server thread
  ::unlink(fifo.c_str());
}

TEST(DeviceDaemon, TheShutdownCommandRampsDownAndExits) {
  const std::string dir = TempDir("shutdown");
  InProcess d(SimConfig(dir, "", "ramp_s = 0.2\n"));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  EXPECT_TRUE(WaitState(c, "running"));
  const json r = c.Cmd("shutdown");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(d.Stop(), kDaemonOk);
  EXPECT_NE(::access(d.cfg().control.socket.c_str(), F_OK), 0);  // socket removed
}

TEST(DeviceDaemon, TheControllerSwapAllocatesNothingOnTheRtSide) {
  auto make = [] {
    return std::make_unique<AdaptiveWeightedController>(LoadControllerFile(kController).controller);
  };
  ControllerSlot slot(make());
  SensorSignals s;
  s.driver_acceleration_m_per_s2 = 0.3;
  s.seat_displacement_m = 0.001;
  std::atomic<bool> stop{false};
  long allocs = -1;
  std::atomic<std::uint64_t> steps{0};
  std::thread rt([&] {
    test_support::AllocationCounter count;
    while (!stop.load()) {
      s.time_s += 0.002;
      slot.Step(s);
      ++steps;
    }
    allocs = count.count();
  });
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(slot.Install(make(), 5.0));
  stop.store(true);
  rt.join();
  EXPECT_EQ(slot.swaps(), 5u);
  EXPECT_EQ(allocs, 0);
  EXPECT_GT(steps.load(), 0u);
  EXPECT_THROW(
      {
        auto f = LoadControllerFile(kController).controller;
        f.sample_time_s = 0.001;
        f.rate_filter_hz = 100;
        slot.Install(std::make_unique<AdaptiveWeightedController>(f), 1.0);
      },
      ConfigError);
}

TEST(DeviceDaemon, TheDaemonsRtPathAllocatesNothing) {
  // The objects the daemon's RT thread runs: RtLoop on the sim backend whose platform is a
  // PlatformMix, the ControllerSlot as controller and signal source, the log ring. An excitation
  // switches in and is faded out while the allocations are counted (Start and Stop, the control
  // side, happen before).
  const DaemonConfig cfg = ParseDaemonConfig(SimConfig("/tmp"), "t.toml", "/");
  BackendBundle b = MakeBackend(cfg);
  ASSERT_NE(b.platform, nullptr);
  b.platform->Start(MakeExcitationFromSpec("sine:2:1.5", 4.0), "sine", 1.0, INFINITY, 0.5);
  b.platform->Stop(3.0);
  ControllerSlot slot(std::make_unique<AdaptiveWeightedController>(cfg.controller.controller));
  Calibration cal(cfg.calibration);
  FakeClock clock;
  LogRing<LogRecord> ring(512);  // overflows too: also without allocation
  RtLoop loop(clock, *b.backend, slot, cal, cfg.supervisor, &ring, cfg.loop);
  loop.SetSignalSource(&slot);
  ASSERT_TRUE(b.backend->Configure().ok());
  ASSERT_TRUE(b.backend->Activate().ok());
  loop.Run(100);
  loop.Request(SupervisorRequest::kArm);
  test_support::AllocationCounter count;
  loop.Run(2000);  // 4 s of plant time: through the switch-in at 1 s and the fade-out at 3 s
  EXPECT_EQ(count.count(), 0);
  EXPECT_EQ(loop.supervisor().state(), SupervisorState::kRunning);
  EXPECT_GT(ring.overflows(), 0u);
  EXPECT_NE(loop.last().controller_signals.enable_gain, 0.0);  // the signals are logged
}

// ---- Real processes ---------------------------------------------------------------------------

using Process = test_support::ChildProcess;

// A UDP port that was free a moment ago (bound to port 0, read back, closed).
int FreeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

int RigPort(Process& rig) {
  const std::string line = rig.WaitFor("listening on");
  std::smatch m;
  if (std::regex_search(line, m, std::regex(":(\\d+) \\(clock"))) return std::stoi(m[1]);
  return -1;
}

std::string UdpConfig(const std::string& dir, int port, const std::string& extra = "",
                      const std::string& rt_extra = "") {
  return "backend = \"udp\"\ncontroller_file = \"" + kController +
         "\"\n[udp]\nbox_port = " + std::to_string(port) + "\n[rt]\npriority = 0\n" + rt_extra +
         "[control]\nsocket = \"" + dir + "/activeseatd.sock\"\n[log]\ndir = \"" + dir +
         "\"\nautostart = true\nflush_interval_s = 0.2\n" + extra;
}

// The udp tests' budgets, far above any scheduling stall of a loaded machine: 5 s without a
// sample before kFaultStale (box clock), the rig's watchdog after 5 s without a command (box
// clock) or 20 s (host clock, where it counts the periods without one), and a lock-step read
// that waits 10 s for the rig's answer (one late answer would otherwise leave a gap).
const std::string kBoxClockSupervisor = "[supervisor]\nmax_missed_samples = 2500\n";
const std::string kBoxClockWatchdog = "2500";
const std::string kHostClockWatchdog = "10000";
const std::string kLockStepRead = "paced_read_timeout_s = 10.0\n";

std::string OnlyLog(const std::string& dir) {
  std::string found;
  std::FILE* p = ::popen(("ls " + dir + "/*.h5 2>/dev/null").c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) found = std::string(buf).substr(0, std::strlen(buf) - 1);
  ::pclose(p);
  return found;
}

TEST(DeviceDaemonProcess, ClosedLoopTenSecondsAgainstTheVirtualRig) {
  constexpr int kCycles = 5000;  // 10 s at 500 Hz
  const std::string dir = TempDir("closed");
  // Lock-step (host clock): each command advances the rig one period and is answered by one
  // sample, so the sequence has no gap however the shared machine schedules the processes (the
  // read timeout is long enough never to send a second command for one sample).
  Process rig(ACTIVESEAT_VIRTUAL_RIG, {"--clock", "host", "--sine-hz", "2", "--sine-amp-m", "0.006",
                                       "--watchdog-frames", kHostClockWatchdog});
  const int port = RigPort(rig);
  ASSERT_GT(port, 0);
  const std::string cfg = dir + "/rig.toml";
  WriteFile(cfg, UdpConfig(dir, port, "", kLockStepRead));
  Process d(ACTIVESEATD, {"--config", cfg, "--cycles", std::to_string(kCycles)});
  ASSERT_NE(d.WaitFor("running:"), "");
  Client c(dir + "/activeseatd.sock");
  ASSERT_TRUE(c.ok());
  const json arm = c.Cmd("arm");
  ASSERT_EQ(arm["ok"], true) << arm;
  EXPECT_EQ(d.Wait(), 0);
  const std::string path = OnlyLog(dir);
  ASSERT_NE(path, "");
  const Columns col = ReadH5(path);
  EXPECT_EQ(col.meta["complete"], true);
  EXPECT_EQ(col.meta["log_overflows"], 0);
  const auto& cycle = col.col.at("cycle");
  // Every cycle: the kCycles, then the disarm ramp that --cycles ends with.
  ASSERT_GT(cycle.size(), static_cast<std::size_t>(kCycles));
  for (std::size_t i = 0; i < cycle.size(); ++i) ASSERT_EQ(cycle[i], static_cast<double>(i));
  EXPECT_EQ(col.col.at("supervisor_state")[kCycles - 1],
            static_cast<int>(SupervisorState::kRunning));
  ExpectRampDownAtTheEnd(col, kCycles);
  // No gap in the sample sequence: one new sample per cycle.
  const auto& seq = col.col.at("sequence");
  for (int i = 1; i < kCycles; ++i) ASSERT_EQ(seq[i], seq[i - 1] + 1) << "cycle " << i;
  // Stable: it ran (drive enabled, no fault latched) and the stroke stayed inside the soft limit.
  const auto& state = col.col.at("supervisor_state");
  const auto& latched = col.col.at("latched_faults");
  const auto& x = col.col.at("deformation");
  int running = 0;
  double xmax = 0.0;
  for (int i = 0; i < kCycles; ++i) {
    running += state[i] == static_cast<int>(SupervisorState::kRunning);
    ASSERT_EQ(latched[i], 0) << "cycle " << i;
    xmax = std::max(xmax, std::fabs(x[i]));
  }
  EXPECT_GT(running, kCycles / 2);
  EXPECT_LT(xmax, 0.030);
  EXPECT_GT(xmax, 1e-4);  // the platform moved the seat
  std::printf("closed loop: max |x| = %.4g m, %d running cycles\n", xmax, running);
  // The daemon's exit left the rig safe.
  EXPECT_NE(rig.WaitFor("drive disabled"), "");
}

TEST(DeviceDaemonProcess, RealTimeTenSecondsOnTheBoxClock) {
  // The rig owns the 500 Hz clock (as a real box): 10 s of wall-clock time. Every cycle is
  // logged; on a shared machine some samples may arrive late (counted, within the stale budget
  // of 5 s), so the sequence is checked for order and its gaps are reported, not asserted.
  constexpr int kCycles = 5000;
  const std::string dir = TempDir("boxclock");
  Process rig(ACTIVESEAT_VIRTUAL_RIG, {"--clock", "box", "--sine-hz", "2", "--sine-amp-m", "0.006",
                                       "--watchdog-frames", kBoxClockWatchdog});
  const int port = RigPort(rig);
  ASSERT_GT(port, 0);
  const std::string cfg = dir + "/rig.toml";
  WriteFile(cfg, UdpConfig(dir, port, kBoxClockSupervisor));
  Process d(ACTIVESEATD, {"--config", cfg, "--cycles", std::to_string(kCycles)});
  ASSERT_NE(d.WaitFor("running:"), "");
  Client c(dir + "/activeseatd.sock");
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  EXPECT_EQ(d.Wait(), 0);
  const Columns col = ReadH5(OnlyLog(dir));
  EXPECT_EQ(col.meta["log_overflows"], 0);
  const auto& cycle = col.col.at("cycle");
  ASSERT_GT(cycle.size(), static_cast<std::size_t>(kCycles));  // then the disarm ramp
  for (std::size_t i = 0; i < cycle.size(); ++i) ASSERT_EQ(cycle[i], static_cast<double>(i));
  const auto& seq = col.col.at("sequence");
  long gaps = 0, repeats = 0;
  for (int i = 1; i < kCycles; ++i) {
    ASSERT_GE(seq[i], seq[i - 1]) << "cycle " << i;  // never backwards
    gaps += seq[i] - seq[i - 1] > 1;
    repeats += seq[i] == seq[i - 1];
  }
  const auto& latched = col.col.at("latched_faults");
  for (int i = 0; i < kCycles; ++i) ASSERT_EQ(latched[i], 0) << "cycle " << i;
  double xmax = 0.0;
  for (double x : col.col.at("deformation")) xmax = std::max(xmax, std::fabs(x));
  EXPECT_LT(xmax, 0.030);
  std::vector<double> lat = col.col.at("latency_ns");
  std::sort(lat.begin(), lat.end());
  std::printf(
      "box clock, 10 s: %ld sequence gaps, %ld stale cycles in %d; max |x| = %.4g m; period "
      "deviation p50 %.0f ns, p99 %.0f ns, max %.0f ns\n",
      gaps, repeats, kCycles, xmax, lat[lat.size() / 2], lat[lat.size() * 99 / 100], lat.back());
}

TEST(DeviceDaemonProcess, SigtermRampsDownWritesSafeOutputAndACompleteLog) {
  const std::string dir = TempDir("sigterm");
  Process rig(ACTIVESEAT_VIRTUAL_RIG, {"--clock", "box", "--watchdog-frames", kBoxClockWatchdog});
  const int port = RigPort(rig);
  ASSERT_GT(port, 0);
  const std::string cfg = dir + "/rig.toml";
  WriteFile(cfg, UdpConfig(dir, port, kBoxClockSupervisor + "ramp_s = 0.2\n"));
  Process d(ACTIVESEATD, {"--config", cfg});
  ASSERT_NE(d.WaitFor("running:"), "");
  Client c(dir + "/activeseatd.sock");
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  ASSERT_TRUE(WaitState(c, "running"));
  ASSERT_NE(rig.WaitFor("drive enabled"), "");
  kill(d.pid(), SIGTERM);
  EXPECT_EQ(d.Wait(), 0);
  const std::string out = d.All();
  EXPECT_NE(out.find("signal Terminated"), std::string::npos) << out;
  EXPECT_NE(out.find("safe output written"), std::string::npos) << out;
  EXPECT_NE(rig.WaitFor("drive disabled"), "");
  const Columns col = ReadH5(OnlyLog(dir));
  EXPECT_EQ(col.meta["complete"], true);
  const auto& cycle = col.col.at("cycle");
  ASSERT_FALSE(cycle.empty());
  EXPECT_EQ(col.meta["records"], cycle.size());
  for (std::size_t i = 0; i < cycle.size(); ++i) ASSERT_EQ(cycle[i], static_cast<double>(i));
  // The ramp down: disarming, then idle with the drive disabled at the end of the log.
  const auto& state = col.col.at("supervisor_state");
  bool disarming = false;
  for (double s : state)
    disarming = disarming || s == static_cast<int>(SupervisorState::kDisarming);
  EXPECT_TRUE(disarming);
  EXPECT_EQ(state.back(), static_cast<int>(SupervisorState::kIdle));
  EXPECT_EQ(col.col.at("drive_enable").back(), 0.0);
  EXPECT_NE(::access((dir + "/activeseatd.sock").c_str(), F_OK), 0);
}

TEST(DeviceDaemonProcess, SigkillOfTheDaemonDropsTheRigToSafeOutputWithinNFrames) {
  // 1 s: a loaded test machine does not trip it early (a stall of the daemon before the kill
  // would); the frame count itself is what is checked.
  constexpr int kWatchdog = 500;
  const std::string dir = TempDir("sigkill");
  Process rig(ACTIVESEAT_VIRTUAL_RIG,
              {"--clock", "box", "--watchdog-frames", std::to_string(kWatchdog)});
  const int port = RigPort(rig);
  ASSERT_GT(port, 0);
  // The daemon on a known local port, so that after its death this test can take the port and
  // read the sample frames the rig keeps sending to it.
  const int local_port = FreeUdpPort();
  ASSERT_GT(local_port, 0);
  const std::string cfg = dir + "/rig.toml";
  std::string text = UdpConfig(dir, port, kBoxClockSupervisor);
  text.replace(text.find("[udp]\n"), 6, "[udp]\nlocal_port = " + std::to_string(local_port) + "\n");
  WriteFile(cfg, text);
  Process d(ACTIVESEATD, {"--config", cfg});
  ASSERT_NE(d.WaitFor("running:"), "");
  Client c(dir + "/activeseatd.sock");
  ASSERT_EQ(c.Cmd("arm")["ok"], true);
  ASSERT_TRUE(WaitState(c, "running"));
  ASSERT_NE(rig.WaitFor("drive enabled"), "");
  kill(d.pid(), SIGKILL);
  EXPECT_EQ(d.Wait(), 128 + SIGKILL);
  // The rig's own frames after the kill: no new command is acknowledged, the drive-enabled bit
  // is on for at most kWatchdog frames, then the watchdog bit is set with the drive off, and
  // the drive never comes back on.
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(local_port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
  std::vector<SampleFrame> frames;
  while (frames.size() < kWatchdog + 200u) {  // the bite is in there: at most kWatchdog frames
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) break;
    std::uint8_t buf[256];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    SampleFrame f;
    if (n > 0 && DecodeSample(buf, static_cast<std::size_t>(n), &f) == FrameStatus::kOk)
      frames.push_back(f);
  }
  ::close(fd);
  ASSERT_GE(frames.size(), kWatchdog + 100u);
  int driving = 0;
  bool bit_seen = false;
  for (const SampleFrame& f : frames) {
    EXPECT_EQ(f.last_command_seq, frames[0].last_command_seq);  // nothing after the kill
    const bool on = (f.status & kStatusDriveEnabled) != 0;
    driving += on;
    if (bit_seen) EXPECT_FALSE(on) << "frame " << f.seq;
    if (f.status & kStatusWatchdogBitten) {
      bit_seen = true;
      EXPECT_FALSE(on) << "frame " << f.seq;
    }
  }
  EXPECT_TRUE(bit_seen);
  EXPECT_LE(driving, kWatchdog);
  const std::string bitten = rig.WaitFor("watchdog bitten");
  ASSERT_NE(bitten, "");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      bitten, m,
      std::regex("at tick (\\d+) after (\\d+) missed frames \\(last command at tick (\\d+)\\)")));
  EXPECT_LE(std::stol(m[1]) - std::stol(m[3]), kWatchdog);
  EXPECT_NE(bitten.find("drive disabled"), std::string::npos);
  EXPECT_NE(bitten.find("held 0 V"), std::string::npos);
  // The HDF5 file of a killed daemon is readable up to its last flush.
  const Columns col = ReadH5(OnlyLog(dir));
  EXPECT_EQ(col.meta["complete"], false);
}

TEST(DeviceDaemonProcess, ALogOnAFullDiskIsReportedAndTheExitStatusIs4) {
  const std::string dir = TempDir("fulldisk");
  const std::string cfg = dir + "/sim.toml";
  WriteFile(cfg,
            SimConfig(dir, "autostart = true\nflush_interval_s = 0.1\nreserve_bytes = 65536\n"));
  // (The space reserve, a file of its own, must fit the limit.)
  // Files may not grow beyond 200 KiB (SIGXFSZ ignored: writes fail with EFBIG, as on ENOSPC).
  Process d("/bin/sh", {"-c", "trap '' XFSZ; ulimit -f 200; exec " + std::string(ACTIVESEATD) +
                                  " --config " + cfg + " --cycles 1500"});
  ASSERT_NE(d.WaitFor("running:"), "");
  Client c(dir + "/activeseatd.sock");
  ASSERT_TRUE(c.ok());
  ASSERT_NE(d.WaitFor("error: telemetry:"), "");
  const json st = c.Cmd("status");
  if (st.is_object()) {  // unless the 1500 cycles are over already
    EXPECT_EQ(st["result"]["logging"]["ok"], false) << st;
    EXPECT_TRUE(st["result"]["logging"]["error"].is_string()) << st;
  }
  EXPECT_EQ(d.Wait(), kDaemonLogFailed);
  EXPECT_NE(d.All().find("exit status 4"), std::string::npos);
}

TEST(DeviceDaemon, StopLogOfAFailedLogReplies_io_error) {
  // The write failure here: the CSV log's final file cannot be created (its directory is made
  // read-only while logging; root ignores the mode, so a removed directory is used instead).
  const std::string dir = TempDir("stoplog_fail");
  const std::string sub = dir + "/logs";
  ::mkdir(sub.c_str(), 0755);
  InProcess d(SimConfig(sub));
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.Call({{"cmd", "start_log"}, {"path", "x.csv"}})["ok"], true);
  usleep(100000);
  ASSERT_EQ(std::system(("rm -rf " + sub).c_str()), 0);
  const json r = c.Cmd("stop_log");
  EXPECT_EQ(r["ok"], false) << r;
  EXPECT_EQ(r["error"]["code"], "io_error") << r;
  EXPECT_NE(r["error"]["message"].get<std::string>().find(sub + "/x.csv"), std::string::npos);
  const json st = c.Cmd("status")["result"]["logging"];
  EXPECT_EQ(st["ok"], false) << st;  // sticky
  EXPECT_EQ(d.Stop(), kDaemonLogFailed);
}

TEST(DeviceDaemonProcess, ConfigErrorsExitWithStatus2AndTheKey) {
  const std::string dir = TempDir("cfgerr");
  const std::string cfg = dir + "/bad.toml";
  WriteFile(cfg, SimConfig(dir, "", "stroke_soft_limit_m = -0.01\n"));
  Process d(ACTIVESEATD, {"--config", cfg});
  EXPECT_EQ(d.Wait(), 2);
  const std::string out = d.All();
  EXPECT_NE(out.find(cfg + ": supervisor.stroke_soft_limit_m = -0.01"), std::string::npos) << out;
  Process e(ACTIVESEATD, {"--config", dir + "/missing.toml"});
  EXPECT_EQ(e.Wait(), 2);
  Process f(ACTIVESEATD, {"--cycles", "x"});
  EXPECT_EQ(f.Wait(), 2);
}

TEST(DeviceDaemonProcess, ASecondDaemonOnTheSameSocketIsRefused) {
  const std::string dir = TempDir("twice");
  const std::string cfg = dir + "/sim.toml";
  WriteFile(cfg, SimConfig(dir));
  Process a(ACTIVESEATD, {"--config", cfg});
  ASSERT_NE(a.WaitFor("running:"), "");
  Process b(ACTIVESEATD, {"--config", cfg});
  EXPECT_EQ(b.Wait(), 1);
  EXPECT_NE(b.All().find("another daemon is listening"), std::string::npos);
  Client c(dir + "/activeseatd.sock");  // the first one still answers
  EXPECT_EQ(c.Cmd("status")["ok"], true);
  EXPECT_EQ(c.Cmd("shutdown")["ok"], true);
  EXPECT_EQ(a.Wait(), 0);
}

TEST(DeviceDaemon, StartExcitationMovesTheSimulatedPlatformAndStopFadesItOut) {
  const std::string dir = TempDir("exc");
  // Platform at rest ([sim] sine_amplitude_m = 0) until the socket starts a sine.
  std::string toml = SimConfig(dir);
  toml.replace(toml.find("sine_amplitude_m = 0.004"), 24, "sine_amplitude_m = 0.0");
  InProcess d(toml);
  Client c(d.cfg().control.socket);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.Call({{"cmd", "start_log"}, {"path", "exc.h5"}})["ok"], true);
  EXPECT_EQ(c.Cmd("status")["result"]["excitation"]["active"], false);
  const json bad = c.Call({{"cmd", "start_excitation"}, {"excitation", "sine:2"}});
  EXPECT_EQ(bad["error"]["code"], "invalid_argument");
  EXPECT_NE(bad["error"]["message"].get<std::string>().find("sine:2"), std::string::npos);
  EXPECT_EQ(c.Call({{"cmd", "start_excitation"}})["error"]["code"], "bad_request");
  const json r =
      c.Call({{"cmd", "start_excitation"}, {"excitation", "sine:2:1.5"}, {"duration_s", 20.0}});
  ASSERT_EQ(r["ok"], true) << r;
  EXPECT_EQ(r["result"]["name"], "sine:2:1.5");
  const json st = c.Cmd("status")["result"]["excitation"];
  EXPECT_EQ(st["active"], true);
  EXPECT_EQ(st["name"], "sine:2:1.5");
  EXPECT_EQ(c.Call({{"cmd", "start_excitation"}, {"excitation", "EM3"}})["error"]["code"],
            "rejected");  // one at a time
  // Past the switch-in (25 cycles ahead), the 1 s fade-in and one period at full amplitude, on
  // the plant's clock (the loop's cycles).
  ASSERT_TRUE(WaitCycles(c, 25 + 500 + 250));
  EXPECT_EQ(c.Cmd("stop_excitation")["ok"], true);
  // The 0.5 s fade-out, ending on the plant's clock.
  EXPECT_TRUE(WaitStatus(c, [](const json& r) { return r["excitation"]["active"] == false; }));
  ASSERT_EQ(c.Cmd("stop_log")["ok"], true);
  EXPECT_EQ(d.Stop(), kDaemonOk);
  const Columns col = ReadH5(dir + "/exc.h5");
  const auto& xb = col.col.at("platform_displacement");
  ASSERT_GT(xb.size(), 1000u);
  // X = A/ω² of the requested 1.5 m/s² at 2 Hz; the ADC resolves 20 V/65536 · 0.025 m/V.
  const double X = 1.5 / std::pow(2 * M_PI * 2.0, 2), lsb = 20.0 / 65536 * 0.025;
  double peak = 0.0;
  for (double v : xb) peak = std::max(peak, std::fabs(v));
  EXPECT_NEAR(peak, X, 2 * lsb);
  EXPECT_LE(std::fabs(xb.front()), lsb);  // at rest before
  EXPECT_LE(std::fabs(xb.back()), lsb);   // and after the fade-out
}

TEST(DeviceDaemonProcess, StartExcitationOnTheUdpBackendMovesTheVirtualRigsPlatform) {
  const std::string dir = TempDir("udpexc");
  Process rig(ACTIVESEAT_VIRTUAL_RIG,
              {"--clock", "box", "--sine-amp-m", "0", "--watchdog-frames", kBoxClockWatchdog});
  const int port = RigPort(rig);
  ASSERT_GT(port, 0);
  const std::string cfg = dir + "/rig.toml";
  WriteFile(cfg, UdpConfig(dir, port, kBoxClockSupervisor));
  Process d(ACTIVESEATD, {"--config", cfg});
  ASSERT_NE(d.WaitFor("running:"), "");
  Client c(dir + "/activeseatd.sock");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.Call({{"cmd", "start_excitation"},
                    {"excitation", "sine:2:" + std::string(80, '1')}})["error"]["code"],
            "invalid_argument");  // does not fit in the frame
  EXPECT_EQ(c.Call({{"cmd", "start_excitation"}, {"excitation", "EM12"}})["error"]["code"],
            "invalid_argument");
  const json r =
      c.Call({{"cmd", "start_excitation"}, {"excitation", "sine:2:1.5"}, {"duration_s", 30.0}});
  ASSERT_EQ(r["ok"], true) << r;
  EXPECT_NE(rig.WaitFor("excitation sine:2:1.5 starts at"), "");
  EXPECT_EQ(c.Cmd("status")["result"]["excitation"]["name"], "sine:2:1.5");
  EXPECT_EQ(c.Call({{"cmd", "start_excitation"}, {"excitation", "EM3"}})["error"]["code"],
            "rejected");
  // Past the 1 s fade-in and one period at full amplitude, on the box's clock: 750 new samples
  // (a sleep, or the daemon's cycles, may pass while the box is starved and its time stands).
  ASSERT_TRUE(WaitNewSamples(c, 750));
  ASSERT_EQ(c.Cmd("stop_excitation")["ok"], true);
  EXPECT_NE(rig.WaitFor("excitation sine:2:1.5 stopped"), "");
  // The 0.5 s fade-out on the box's clock, and some samples at rest after it in the log; the
  // daemon, which counts the fade-out on its own cycles, reports it over.
  ASSERT_TRUE(WaitNewSamples(c, 400));
  EXPECT_TRUE(WaitStatus(c, [](const json& r) { return r["excitation"]["active"] == false; }));
  ASSERT_EQ(c.Cmd("shutdown")["ok"], true);
  EXPECT_EQ(d.Wait(), 0);
  const Columns col = ReadH5(OnlyLog(dir));
  const auto& xb = col.col.at("platform_displacement");
  ASSERT_GT(xb.size(), 1000u);
  const double X = 1.5 / std::pow(2 * M_PI * 2.0, 2), lsb = 20.0 / 65536 * 0.025;
  double peak = 0.0;
  for (double v : xb) peak = std::max(peak, std::fabs(v));
  EXPECT_NEAR(peak, X, 3 * lsb);
  EXPECT_LE(std::fabs(xb.front()), lsb);
  EXPECT_LE(std::fabs(xb.back()), lsb);
}

}  // namespace
}  // namespace activeseat
