// Device layer figures (issue 6, reported in BENCHMARKS.md, never asserted):
//  * cycle compute time: one RtLoop::RunCycle with the sim backend on the FakeClock (plant RK4
//    included), and the shipped controller + supervisor alone on recorded samples;
//  * loop jitter: the sim backend on the real MonotonicClock at 500 Hz for 4 s, wake latency
//    p50/p99/max as counters (the machine is not an RT kernel and is shared: read them as "this
//    machine, now");
//  * UDP round trip against a real activeseat-virtual-rig process on 127.0.0.1 (host-clocked:
//    each command is answered by one sample after one plant period), p50/p99/max.
#include <benchmark/benchmark.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "controller_files/controller_file.hpp"
#include "device/rt_loop.hpp"
#include "device/sim_backend.hpp"
#include "device/udp_backend.hpp"
#include "plant/random_excitation.hpp"
#include "runtime/adaptive_weighted_controller.hpp"

namespace activeseat {
namespace {

AdaptiveWeightedConfig ShippedController() {
  return LoadControllerFile(std::string(ACTIVESEAT_DATA_DIR) + "/controllers/default.toml")
      .controller;
}

BandLimitedRandomParams Road(double duration_s) {
  BandLimitedRandomParams p;  // 1.5 m/s² r.m.s., 1–10 Hz (tests/cpp/test_device_sim.cpp)
  p.low_frequency_hz = 1.0;
  p.duration_s = duration_s;
  p.seed = 11;
  return p;
}

SupervisorConfig TolerantSupervisor() {
  SupervisorConfig sc;  // a loaded machine must not fault a measurement run
  sc.max_consecutive_overruns = 1000000;
  sc.max_overruns_per_window = 1000000;
  return sc;
}

// Percentile of a sorted vector (nearest rank).
double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return NAN;
  const std::size_t i = static_cast<std::size_t>(std::ceil(p * sorted.size())) - 1;
  return sorted[std::min(i, sorted.size() - 1)];
}

// One RtLoop cycle, sim backend, FakeClock: read (one RK4 sample of the plant, 8 substeps),
// calibrate, controller, supervisor, write, log push.
void BM_RtLoopCycleSimFakeClock(benchmark::State& state) {
  const BandLimitedRandomExcitation exc(Road(1e4));
  SimBackendConfig bc;
  SimBackend backend(bc, exc);
  Calibration cal(bc.calibration);
  AdaptiveWeightedController ctrl(ShippedController());
  FakeClock clock;
  LogRing<LogRecord> ring(1024);
  RtLoop loop(clock, backend, ctrl, cal, SupervisorConfig{}, &ring, RtLoopConfig{});
  backend.Configure();
  backend.Activate();
  loop.Request(SupervisorRequest::kArm);
  loop.Run(500);  // past the arm ramp
  LogRecord sink;
  for (auto _ : state) {
    benchmark::DoNotOptimize(loop.RunCycle());
    ring.pop(sink);  // keep the ring from filling (a consumer's work, inside the timing)
  }
  state.counters["running"] = loop.supervisor().state() == SupervisorState::kRunning ? 1 : 0;
}
BENCHMARK(BM_RtLoopCycleSimFakeClock);

// The loop's own work without the plant: Controller::Step + Supervisor::Step on 1024 samples
// recorded from the sim backend in closed loop.
void BM_ControllerAndSupervisorStep(benchmark::State& state) {
  constexpr int kN = 1024;
  static const std::vector<SensorSample> samples = [] {
    const BandLimitedRandomExcitation exc(Road(10.0));
    SimBackendConfig bc;
    SimBackend backend(bc, exc);
    Calibration cal(bc.calibration);
    AdaptiveWeightedController ctrl(ShippedController());
    FakeClock clock;
    LogRing<LogRecord> ring(4000);
    RtLoop loop(clock, backend, ctrl, cal, SupervisorConfig{}, &ring, RtLoopConfig{});
    backend.Configure();
    backend.Activate();
    loop.Request(SupervisorRequest::kArm);
    loop.Run(1000 + kN);
    std::vector<SensorSample> out;
    LogRecord r;
    for (int i = 0; ring.pop(r); ++i)
      if (i >= 1000) out.push_back(r.sample);
    return out;
  }();
  AdaptiveWeightedController ctrl(ShippedController());
  Supervisor sup(TolerantSupervisor());
  SupervisorInput in;
  in.read_status = ReadStatus::kOk;
  in.request = SupervisorRequest::kArm;
  std::size_t i = 0;
  std::uint32_t seq = 0;
  std::vector<SensorSample> work = samples;
  for (auto _ : state) {
    SensorSample& s = work[i];
    s.seq = seq++;
    SensorSignals sig;
    sig.time_s = seq * 0.002;
    sig.sample_time_s = 0.002;
    sig.platform_displacement_m = s.platform_displacement_m;
    sig.seat_displacement_m = s.seat_displacement_m;
    sig.seat_acceleration_m_per_s2 = s.seat_acceleration_m_per_s2;
    sig.driver_acceleration_m_per_s2 = s.driver_acceleration_m_per_s2;
    const ControlOutput out = ctrl.Step(sig);
    in.sample = &s;
    in.command_V = out.command_V;
    benchmark::DoNotOptimize(sup.Step(in));
    in.request = SupervisorRequest::kNone;
    i = (i + 1) % work.size();
  }
  state.counters["samples"] = static_cast<double>(samples.size());
}
BENCHMARK(BM_ControllerAndSupervisorStep);

// 4 s at 500 Hz on CLOCK_MONOTONIC with the sim backend: wake latency per cycle (the loop's
// latency_ns) → p50 / p99 / max [µs], overruns. One iteration; the time is wall clock.
void BM_LoopJitterSimMonotonic500Hz(benchmark::State& state) {
  constexpr long kCycles = 2000;
  for (auto _ : state) {
    const BandLimitedRandomExcitation exc(Road(10.0));
    SimBackendConfig bc;
    SimBackend backend(bc, exc);
    Calibration cal(bc.calibration);
    AdaptiveWeightedController ctrl(ShippedController());
    MonotonicClock clock;
    LogRing<LogRecord> ring(kCycles);
    RtLoop loop(clock, backend, ctrl, cal, TolerantSupervisor(), &ring, RtLoopConfig{});
    backend.Configure();
    backend.Activate();
    loop.Request(SupervisorRequest::kArm);
    loop.Run(kCycles);
    std::vector<double> lat, exec;
    LogRecord r;
    while (ring.pop(r)) {
      lat.push_back(r.latency_ns * 1e-3);
      exec.push_back(r.prev_exec_ns * 1e-3);
    }
    std::sort(lat.begin(), lat.end());
    std::sort(exec.begin(), exec.end());
    state.counters["cycles"] = static_cast<double>(lat.size());
    state.counters["wake_p50_us"] = Percentile(lat, 0.50);
    state.counters["wake_p99_us"] = Percentile(lat, 0.99);
    state.counters["wake_max_us"] = lat.empty() ? NAN : lat.back();
    state.counters["exec_p50_us"] = Percentile(exec, 0.50);
    state.counters["exec_max_us"] = exec.empty() ? NAN : exec.back();
    state.counters["overrun_events"] = static_cast<double>(loop.stats().overrun_events);
    state.counters["missed_cycles"] = static_cast<double>(loop.stats().missed_cycles);
  }
}
BENCHMARK(BM_LoopJitterSimMonotonic500Hz)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

// activeseat-virtual-rig as a child process (as tests/cpp/test_device_udp.cpp spawns it).
class Rig {
 public:
  Rig() {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], 2);
      close(fds[0]);
      close(fds[1]);
      execl(ACTIVESEAT_VIRTUAL_RIG, ACTIVESEAT_VIRTUAL_RIG, "--clock", "host", "--watchdog-frames",
            "100000000", nullptr);
      _exit(127);
    }
    close(fds[1]);
    fd_ = fds[0];
    std::string text;
    while (text.find('\n') == std::string::npos) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 30000) <= 0) return;
      char buf[512];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) return;
      text.append(buf, static_cast<std::size_t>(n));
    }
    std::smatch m;
    if (std::regex_search(text, m, std::regex(":(\\d+) \\(clock"))) port_ = std::stoi(m[1]);
  }
  ~Rig() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) close(fd_);
  }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  int port_ = 0;
};

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// Round trip write(command) → read(the sample it caused): two loopback datagrams, the rig's
// frame checks and one plant period of its sim backend.
void BM_UdpRoundTripVirtualRig(benchmark::State& state) {
  Rig rig;
  if (rig.port() <= 0) {
    state.SkipWithError("activeseat-virtual-rig did not start");
    return;
  }
  UdpBackendConfig uc;
  uc.box_port = rig.port();
  UdpBackend udp(uc);
  if (!udp.Configure().ok() || !udp.Activate().ok()) {
    state.SkipWithError("udp backend did not configure");
    return;
  }
  SensorSample s;
  udp.read(s, 1000000000);  // the answer to configure's safe frame
  std::vector<double> rtt;
  rtt.reserve(1 << 20);
  Command cmd;  // drive disabled, zero command: the rig simulates, nothing is driven
  std::uint64_t lost = 0;
  for (auto _ : state) {
    const std::int64_t t0 = NowNs();
    udp.write(cmd);
    const ReadStatus rs = udp.read(s, 1000000000);
    const std::int64_t t1 = NowNs();
    if (rs == ReadStatus::kOk)
      rtt.push_back((t1 - t0) * 1e-3);
    else
      ++lost;
  }
  std::sort(rtt.begin(), rtt.end());
  state.counters["rtt_p50_us"] = Percentile(rtt, 0.50);
  state.counters["rtt_p99_us"] = Percentile(rtt, 0.99);
  state.counters["rtt_max_us"] = rtt.empty() ? NAN : rtt.back();
  state.counters["lost"] = static_cast<double>(lost);
  udp.Deactivate();
  udp.Shutdown();
}
BENCHMARK(BM_UdpRoundTripVirtualRig)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace activeseat
