// The udp backend against activeseat-virtual-rig as a real process on 127.0.0.1: the closed loop
// (identical to the in-process sim backend, no gap in the sequence), packet loss and reordering,
// and SIGKILL of the host side, after which the rig's watchdog reaches safe output within N
// frames. No timing is asserted; the generous timeouts only stop a hung test. The loops run on
// CLOCK_MONOTONIC without SCHED_FIFO, on a machine that may be loaded: staleness budgets, read
// timeouts and the rig's watchdog (where it is not the subject) are far above any scheduling
// stall, and a budget that is the subject is tested in lock-step (host clock), where a stall of
// either process loses no sample.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <regex>
#include <string>
#include <vector>

#include "controller_files/controller_file.hpp"
#include "device/rt_loop.hpp"
#include "device/sim_backend.hpp"
#include "device/udp_backend.hpp"
#include "device/virtual_rig.hpp"
#include "device_test_process.hpp"
#include "runtime/adaptive_weighted_controller.hpp"

namespace activeseat {
namespace {

AdaptiveWeightedConfig ShippedController() {
  return LoadControllerFile(std::string(ACTIVESEAT_DATA_DIR) + "/controllers/default.toml")
      .controller;
}

// The virtual rig as a child process; its stderr is read line by line.
class RigProcess : public test_support::ChildProcess {
 public:
  explicit RigProcess(const std::vector<std::string>& args)
      : ChildProcess(ACTIVESEAT_VIRTUAL_RIG, args) {
    const std::string line = WaitFor("listening on");
    std::smatch m;
    if (std::regex_search(line, m, std::regex(":(\\d+) \\(clock"))) port_ = std::stoi(m[1]);
  }
  int port() const { return port_; }
  // SIGTERM, then the exit line; returns the exit status.
  int Terminate(std::string* exit_line) {
    ::kill(pid(), SIGTERM);
    *exit_line = WaitFor("virtual-rig: exit");
    return Wait();
  }

 private:
  int port_ = 0;
};

long Field(const std::string& line, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(line, m, std::regex(key + "=(\\d+)"))) return -1;
  return std::stol(m[1]);
}

std::vector<LogRecord> Drain(LogRing<LogRecord>& ring) {
  std::vector<LogRecord> v;
  LogRecord r;
  while (ring.pop(r)) v.push_back(r);
  return v;
}

TEST(DeviceUdp, ClosedLoopMatchesTheInProcessSimBackendWithNoGap) {
  constexpr long kCycles = 2500;  // 5 s of rig time
  RigProcess rig(
      {"--clock", "host", "--watchdog-frames", "10000", "--sine-hz", "2", "--sine-amp-m", "0.008"});
  ASSERT_GT(rig.port(), 0);
  UdpBackendConfig uc;
  uc.box_port = rig.port();
  UdpBackend udp(uc);
  Calibration cal;
  AdaptiveWeightedController ctrl(ShippedController());
  MonotonicClock clock;
  LogRing<LogRecord> ring(kCycles);
  RtLoopConfig lc;
  lc.paced_read_timeout_s = 10.0;  // lock-step: wait for the rig's answer, however late
  RtLoop loop(clock, udp, ctrl, cal, SupervisorConfig{}, &ring, lc);
  ASSERT_TRUE(udp.Configure().ok());
  ASSERT_TRUE(udp.Activate().ok());
  loop.Request(SupervisorRequest::kArm);
  loop.Run(kCycles);
  ASSERT_TRUE(udp.Deactivate().ok());
  // Deactivate's safe write reached the box: it disables the drive.
  EXPECT_NE(rig.WaitFor("drive disabled"), "");
  const std::vector<LogRecord> log = Drain(ring);

  // The same loop in-process on the sim backend, with the rig's plant, excitation and converters.
  VirtualRigConfig rc;
  rc.sine_amplitude_m = 0.008;
  const std::unique_ptr<Excitation> exc = VirtualRigExcitation(rc);
  SimBackend sim(rc.sim, *exc);
  AdaptiveWeightedController ctrl2(ShippedController());
  FakeClock fake;
  LogRing<LogRecord> ring2(kCycles);
  RtLoop loop2(fake, sim, ctrl2, cal, SupervisorConfig{}, &ring2, RtLoopConfig{});
  ASSERT_TRUE(sim.Configure().ok());
  ASSERT_TRUE(sim.Activate().ok());
  loop2.Request(SupervisorRequest::kArm);
  loop2.Run(kCycles);
  const std::vector<LogRecord> ref = Drain(ring2);

  ASSERT_EQ(log.size(), static_cast<std::size_t>(kCycles));
  ASSERT_EQ(ref.size(), static_cast<std::size_t>(kCycles));
  double peak_u = 0.0, peak_x = 0.0;
  for (long k = 0; k < kCycles; ++k) {
    ASSERT_EQ(log[k].read_status, ReadStatus::kOk) << k;
    ASSERT_EQ(log[k].sample.seq, static_cast<std::uint32_t>(k)) << k;  // no gap
    ASSERT_EQ(log[k].faults, 0u) << k;
    ASSERT_EQ(log[k].sample.raw_counts, ref[k].sample.raw_counts) << k;  // same plant, same loop
    ASSERT_EQ(log[k].command.dac_counts, ref[k].command.dac_counts) << k;
    peak_u = std::max(peak_u, std::fabs(log[k].command.command_V));
    peak_x = std::max(peak_x, std::fabs(log[k].sample.stroke_m()));
  }
  EXPECT_EQ(log.back().state, SupervisorState::kRunning);
  EXPECT_GT(peak_u, 0.1);    // the controller acted through the UDP link
  EXPECT_LT(peak_x, 0.040);  // bounded stroke
  EXPECT_EQ(udp.stats().bad_frames, 0u);
  EXPECT_EQ(udp.stats().late, 0u);
  ASSERT_TRUE(udp.Shutdown().ok());
  std::string exit_line;
  EXPECT_EQ(rig.Terminate(&exit_line), 0);
  EXPECT_EQ(Field(exit_line, "bad_frames"), 0) << exit_line;
  EXPECT_EQ(Field(exit_line, "late_commands"), 0) << exit_line;
  EXPECT_GE(Field(exit_line, "commands"), kCycles) << exit_line;
}

TEST(DeviceUdp, PacketLossAndReorderingAreCountedAndNeverUsed) {
  constexpr long kCycles = 1000;  // 2 s at the rig's 500 Hz clock
  RigProcess rig(
      {"--clock", "box", "--watchdog-frames", "2500", "--drop-every", "50", "--swap-every", "70"});
  ASSERT_GT(rig.port(), 0);
  UdpBackendConfig uc;
  uc.box_port = rig.port();
  UdpBackend udp(uc);
  Calibration cal;
  AdaptiveWeightedController ctrl(ShippedController());
  MonotonicClock clock;
  LogRing<LogRecord> ring(kCycles);
  SupervisorConfig sc;
  // Tolerate the injected loss and a stalled host (5 s: the box keeps sending meanwhile, so a
  // stall is a gap in the sequence, counted as lost, never a fault here).
  sc.max_missed_samples = 2500;
  RtLoopConfig lc;
  lc.paced_read_timeout_s = 0.05;
  RtLoop loop(clock, udp, ctrl, cal, sc, &ring, lc);
  ASSERT_TRUE(udp.Configure().ok());
  ASSERT_TRUE(udp.Activate().ok());
  loop.Request(SupervisorRequest::kArm);
  loop.Run(kCycles);
  ASSERT_TRUE(udp.Deactivate().ok());
  const std::vector<LogRecord> log = Drain(ring);
  ASSERT_EQ(log.size(), static_cast<std::size_t>(kCycles));
  bool have = false;
  std::uint32_t prev = 0, first = 0;
  long delivered = 0;
  for (const LogRecord& r : log) {
    ASSERT_EQ(r.faults, 0u) << r.cycle;
    if (r.read_status != ReadStatus::kOk) continue;
    const std::uint32_t s = r.sample.seq;
    if (have) ASSERT_GT(s, prev) << "cycle " << r.cycle;  // never backwards (reordering)
    if (!have) first = s;
    ASSERT_FALSE(s > 0 && s % 50 == 0) << "dropped frame " << s << " delivered";
    ASSERT_FALSE(s > 0 && s % 70 == 0) << "reordered frame " << s << " delivered after " << s + 1;
    have = true;
    prev = s;
    ++delivered;
  }
  ASSERT_TRUE(have);
  long injected = 0;  // dropped or reordered frames inside the delivered range
  for (std::uint32_t s = first + 1; s < prev; ++s) injected += (s % 50 == 0) || (s % 70 == 0);
  EXPECT_GT(injected, 10);
  EXPECT_GE(static_cast<long>(loop.supervisor().stats().lost_samples), injected);
  EXPECT_EQ(static_cast<long>(prev - first) + 1 - delivered,
            static_cast<long>(loop.supervisor().stats().lost_samples));
  EXPECT_EQ(log.back().state, SupervisorState::kRunning);  // the loss stayed within the budget
  ASSERT_TRUE(udp.Shutdown().ok());
  std::string exit_line;
  EXPECT_EQ(rig.Terminate(&exit_line), 0);
  const long ticks = Field(exit_line, "ticks");
  EXPECT_EQ(Field(exit_line, "dropped"), (ticks - 1) / 50) << exit_line;
  EXPECT_GT(Field(exit_line, "swapped"), 0) << exit_line;
}

TEST(DeviceUdp, AVanishedRigMakesTheHostSafeAfterTheStaleBudget) {
  // Lock-step (host clock): the rig answers every command, so until it vanishes no sample is
  // lost however the processes are scheduled, and a cycle misses its sample only if the answer
  // is 0.2 s late. With the budget of 5 the fault therefore needs the rig gone (or stalled for
  // more than 1.2 s), and then comes on the 6th cycle without a sample.
  RigProcess rig({"--clock", "host", "--watchdog-frames", "10000"});
  ASSERT_GT(rig.port(), 0);
  UdpBackendConfig uc;
  uc.box_port = rig.port();
  UdpBackend udp(uc);
  Calibration cal;
  AdaptiveWeightedController ctrl(ShippedController());
  MonotonicClock clock;
  LogRing<LogRecord> ring(2000);
  SupervisorConfig sc;
  sc.max_missed_samples = 5;
  RtLoopConfig lc;
  lc.paced_read_timeout_s = 0.2;
  RtLoop loop(clock, udp, ctrl, cal, sc, &ring, lc);
  ASSERT_TRUE(udp.Configure().ok());
  ASSERT_TRUE(udp.Activate().ok());
  loop.Request(SupervisorRequest::kArm);
  loop.Run(300);
  ASSERT_NE(loop.supervisor().state(), SupervisorState::kFault);
  std::string exit_line;
  rig.Terminate(&exit_line);  // the box is gone: no more samples
  long cycles = 0;
  while (loop.supervisor().state() != SupervisorState::kFault && cycles < 1000) {
    loop.RunCycle();
    ++cycles;
  }
  const std::vector<LogRecord> log = Drain(ring);
  ASSERT_EQ(log.back().state, SupervisorState::kFault);
  const LogRecord& f = log.back();
  EXPECT_TRUE(f.faults & kFaultStale) << f.faults;
  EXPECT_FALSE(f.command.drive_enable);
  EXPECT_EQ(f.command.dac_counts, cal.CommandToCounts(0.0));
  // The fault came exactly when the budget ran out: max_missed_samples cycles without a sample
  // were tolerated, the next one faulted.
  const std::size_t n = log.size();
  ASSERT_GT(n, 7u);
  for (std::size_t i = n - 6; i < n; ++i) EXPECT_EQ(log[i].read_status, ReadStatus::kNoNewSample);
  EXPECT_EQ(log[n - 7].read_status, ReadStatus::kOk);
  for (std::size_t i = n - 7; i < n - 1; ++i) EXPECT_TRUE(log[i].command.drive_enable) << i;
  ASSERT_TRUE(udp.Shutdown().ok());
}

TEST(DeviceUdp, SigkillOfTheHostDropsTheRigToSafeOutputWithinNFrames) {
  // 1 s: a stall of the host on a loaded test machine does not trip it early; the frame count
  // itself is what is checked.
  constexpr int kWatchdogFrames = 500;
  RigProcess rig({"--clock", "box", "--watchdog-frames", std::to_string(kWatchdogFrames)});
  ASSERT_GT(rig.port(), 0);
  const pid_t host = fork();
  if (host == 0) {  // the host side: the loop, armed, running until killed
    UdpBackendConfig uc;
    uc.box_port = rig.port();
    UdpBackend udp(uc);
    Calibration cal;
    AdaptiveWeightedController ctrl(ShippedController());
    MonotonicClock clock;
    SupervisorConfig sc;
    sc.max_missed_samples = 2500;  // a stalled host must not fault and disable the drive early
    RtLoopConfig lc;
    lc.paced_read_timeout_s = 0.05;
    RtLoop loop(clock, udp, ctrl, cal, sc, nullptr, lc);
    if (!udp.Configure().ok() || !udp.Activate().ok()) _exit(3);
    loop.Request(SupervisorRequest::kArm);
    loop.Run(-1);
    _exit(0);
  }
  ASSERT_GT(host, 0);
  const std::string enabled = rig.WaitFor("drive enabled");
  ASSERT_FALSE(enabled.empty());
  usleep(300000);  // let it drive for a while
  kill(host, SIGKILL);
  int status = 0;
  waitpid(host, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string bitten = rig.WaitFor("watchdog bitten");
  ASSERT_FALSE(bitten.empty());
  // The drive stayed enabled from the first enable until the watchdog (the host was driving
  // when it was killed; no earlier trip or disable).
  bool after_enable = false;
  for (const std::string& l : rig.lines()) {
    if (l == enabled) after_enable = true;
    if (l == bitten) break;
    if (after_enable) EXPECT_EQ(l.find("drive disabled"), std::string::npos) << l;
    if (after_enable && l != bitten) EXPECT_EQ(l.find("watchdog"), std::string::npos) << l;
  }
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      bitten, m,
      std::regex("at tick (\\d+) after (\\d+) missed frames \\(last command at tick (\\d+)\\): "
                 "output safe, held (\\S+) V, drive (\\w+)")))
      << bitten;
  const long tick = std::stol(m[1]), missed = std::stol(m[2]), last_cmd = std::stol(m[3]);
  EXPECT_LE(tick - last_cmd, kWatchdogFrames);  // safe within N frames of the last command
  EXPECT_EQ(missed, kWatchdogFrames);
  EXPECT_EQ(std::stod(m[4]), 0.0);  // the DAC holds 0 V (not the last value)
  EXPECT_EQ(m[5], "disabled");
  std::string exit_line;
  EXPECT_EQ(rig.Terminate(&exit_line), 0);
  EXPECT_EQ(Field(exit_line, "watchdog_trips"), 1) << exit_line;
}

}  // namespace
}  // namespace activeseat
