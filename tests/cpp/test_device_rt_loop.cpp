// The RT loop on the fake clock: 10^5 cycles with one injected fault at a time, the shipped
// controller in the loop, overrun skipping, the jitter histogram and no allocation per cycle.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "controller_files/controller_file.hpp"
#include "device/rt_loop.hpp"
#include "device/telemetry_writer.hpp"
#include "device_test_backend.hpp"
#include "runtime/adaptive_weighted_controller.hpp"

namespace activeseat {
namespace {

using test_support::InjectedFault;
using test_support::ScriptedBackend;

constexpr double kT = 0.002;
constexpr long kCycles = 100000;
constexpr long kFaultCycle = 50000;
constexpr long kArmCycle = 10;

AdaptiveWeightedConfig ShippedController() {
  return LoadControllerFile(std::string(ACTIVESEAT_DATA_DIR) + "/controllers/default.toml")
      .controller;
}

struct Rig {
  explicit Rig(InjectedFault f, std::size_t ring_capacity = kCycles + 10)
      : backend(cal, &clock, kT), controller(ShippedController()), ring(ring_capacity) {
    backend.fault = f;
    backend.fault_cycle = f == InjectedFault::kNone ? -1 : kFaultCycle;
    loop = std::make_unique<RtLoop>(clock, backend, controller, cal, SupervisorConfig{}, &ring,
                                    RtLoopConfig{});
    EXPECT_TRUE(backend.Configure().ok());
    EXPECT_TRUE(backend.Activate().ok());
  }
  // Runs `n` cycles, arming before cycle kArmCycle.
  void RunTo(long n) {
    while (static_cast<long>(loop->stats().cycles) < n) {
      if (static_cast<long>(loop->stats().cycles) == kArmCycle)
        loop->Request(SupervisorRequest::kArm);
      loop->RunCycle();
    }
  }
  std::vector<LogRecord> Drain() {
    std::vector<LogRecord> v;
    LogRecord r;
    while (ring.pop(r)) v.push_back(r);
    return v;
  }
  FakeClock clock{1000000000};
  Calibration cal;
  ScriptedBackend backend;
  AdaptiveWeightedController controller;
  LogRing<LogRecord> ring;
  std::unique_ptr<RtLoop> loop;
};

struct LoopFault {
  const char* name;
  InjectedFault fault;
  std::uint32_t bit;
  long detect_delay;  // cycles from the injection to the first cycle that can see it
};

class RtLoopFault : public ::testing::TestWithParam<LoopFault> {};

TEST_P(RtLoopFault, SafeWithinOneCycleLatchedAndNothingLostBefore) {
  const LoopFault lf = GetParam();
  Rig rig(lf.fault);
  rig.RunTo(kCycles);
  const std::vector<LogRecord> log = rig.Drain();
  ASSERT_EQ(log.size(), static_cast<std::size_t>(kCycles));  // every cycle logged
  EXPECT_EQ(rig.ring.overflows(), 0u);
  const long detect = kFaultCycle + lf.detect_delay;
  const std::int32_t zero_counts = rig.cal.CommandToCounts(0.0);
  for (long k = 0; k < kCycles; ++k) {
    const LogRecord& r = log[k];
    ASSERT_EQ(r.cycle, static_cast<std::uint64_t>(k));  // no gap in the cycle counter
    if (k > kArmCycle + 300 && k < detect) {            // running (after the 0.5 s ramp), all clean
      ASSERT_EQ(r.state, SupervisorState::kRunning) << k;
      ASSERT_EQ(r.faults, 0u) << k;
      ASSERT_TRUE(r.command.drive_enable) << k;
      ASSERT_EQ(r.read_status, ReadStatus::kOk) << k;
      ASSERT_EQ(r.sample.seq, static_cast<std::uint32_t>(k)) << k;
    }
    if (k >= detect) {  // the detecting cycle and every later one: safe output, latched
      ASSERT_EQ(r.state, SupervisorState::kFault) << k;
      ASSERT_FALSE(r.command.drive_enable) << k;
      ASSERT_EQ(r.command.command_V, 0.0) << k;
      ASSERT_EQ(r.command.dac_counts, zero_counts) << k;
      ASSERT_TRUE(r.latched_faults & lf.bit) << k;
    }
  }
  EXPECT_TRUE(log[detect].faults & lf.bit) << lf.name << " faults=" << log[detect].faults;
  // The controller was really driving before the fault (not a loop that only writes zeros).
  double peak = 0.0;
  for (long k = kArmCycle + 300; k < detect; ++k)
    peak = std::max(peak, std::fabs(log[k].command.command_V));
  EXPECT_GT(peak, 0.01);
  // The backend saw write() only before the fault and write_safe() from the detecting cycle on.
  EXPECT_EQ(rig.backend.writes, detect - kArmCycle);
  EXPECT_TRUE(rig.backend.last_was_safe);
  EXPECT_EQ(rig.loop->supervisor().stats().fault_cycle, static_cast<std::uint64_t>(detect));
  // The fault's cause is gone (it lasted 50 cycles), yet the fault stayed latched until now;
  // a reset brings the loop back to idle, still safe.
  rig.loop->Request(SupervisorRequest::kReset);
  const LogRecord& after = rig.loop->RunCycle();
  EXPECT_EQ(after.state, SupervisorState::kIdle);
  EXPECT_FALSE(after.command.drive_enable);
  EXPECT_TRUE(rig.backend.Deactivate().ok());
  EXPECT_TRUE(rig.backend.last_was_safe);
}

INSTANTIATE_TEST_SUITE_P(
    OneAtATime, RtLoopFault,
    ::testing::Values(LoopFault{"nan_sensor", InjectedFault::kNanSensor, kFaultSensorInvalid, 0},
                      LoopFault{"out_of_range", InjectedFault::kOutOfRange, kFaultSensorRange, 0},
                      LoopFault{"stale", InjectedFault::kStale, kFaultStale, 0},
                      LoopFault{"end_stop", InjectedFault::kEndStop, kFaultStroke, 0},
                      // The slow read happens in cycle F; cycle F+1 wakes 20 periods late.
                      LoopFault{"overrun", InjectedFault::kOverrun, kFaultOverrun, 1},
                      LoopFault{"estop", InjectedFault::kEstop, kFaultEstop, 0}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(DeviceRtLoop, OverrunsAreSkippedNeverCaughtUp) {
  Rig rig(InjectedFault::kOverrun, 2000);
  rig.backend.fault_cycle = 500;
  rig.backend.fault_cycles = 1;
  rig.backend.stall_periods = 4;  // cycle 501 wakes 3 periods late: within the budget
  const std::int64_t t0 = rig.clock.now_ns();
  rig.RunTo(1000);
  const std::vector<LogRecord> log = rig.Drain();
  ASSERT_EQ(log.size(), 1000u);
  const std::int64_t T = 2000000;
  EXPECT_EQ(log[501].missed_cycles, 3);
  EXPECT_EQ(log[501].t_scheduled_ns - log[500].t_scheduled_ns, 4 * T);  // three slots skipped
  for (int k = 1; k < 1000; ++k) {
    if (k != 501) EXPECT_EQ(log[k].t_scheduled_ns - log[k - 1].t_scheduled_ns, T) << k;
  }
  EXPECT_EQ(rig.loop->stats().overrun_events, 1u);
  EXPECT_EQ(rig.loop->stats().missed_cycles, 3u);
  EXPECT_EQ(rig.loop->supervisor().state(), SupervisorState::kRunning);
  // 1000 cycles plus 3 skipped slots of time elapsed: no burst of catch-up cycles.
  EXPECT_EQ(rig.clock.now_ns() - t0, (1000 - 1 + 3) * T);
  // Jitter histogram: on the fake clock every wake is on time except the late one (3 periods,
  // beyond the last 10 µs bin).
  const RtLoopStats& st = rig.loop->stats();
  std::uint64_t total = 0;
  for (auto n : st.jitter_histogram) total += n;
  EXPECT_EQ(total, 1000u);
  EXPECT_EQ(st.jitter_histogram[0], 999u);
  EXPECT_EQ(st.jitter_histogram[kJitterBins - 1], 1u);
  EXPECT_EQ(st.max_latency_ns, 3 * T);
}

TEST(DeviceRtLoop, TheTimeColumnKeepsTheGapOfSkippedPeriods) {
  Rig rig(InjectedFault::kOverrun, 2000);
  rig.backend.fault_cycle = 500;
  rig.backend.fault_cycles = 1;
  rig.backend.stall_periods = 4;  // cycle 501 wakes 3 periods late
  rig.RunTo(1000);
  const std::vector<LogRecord> log = rig.Drain();
  ASSERT_EQ(log.size(), 1000u);
  const double T = kT;
  const auto& time = TelemetryColumns()[0];
  ASSERT_STREQ(time.name, "time");
  // Independent reference: the slot on the fake clock, relative to the first slot.
  for (std::size_t k = 0; k < log.size(); ++k) {
    const double slot_s = static_cast<double>(log[k].t_scheduled_ns - log[0].t_scheduled_ns) * 1e-9;
    ASSERT_NEAR(time.value(log[k], T), slot_s, 1e-9) << "cycle " << k;
  }
  EXPECT_NEAR(time.value(log[501], T) - time.value(log[500], T), 4 * T, 1e-12);
}

TEST(DeviceRtLoop, RunWithDisarmAtEndRampsDownToIdleAfterTheCycles) {
  Rig rig(InjectedFault::kNone, 4000);
  rig.RunTo(1000);  // armed at cycle 10, running by now
  ASSERT_EQ(rig.loop->supervisor().state(), SupervisorState::kRunning);
  rig.Drain();
  // A client's arm posted while the loop ramps down does not win.
  rig.loop->Request(SupervisorRequest::kArm);
  const std::uint64_t n = rig.loop->Run(100, /*disarm_at_end=*/true);
  const std::vector<LogRecord> log = rig.Drain();
  ASSERT_EQ(log.size(), n);
  // Independent count: ramp_s / T cycles of the ramp after the 100 (α from 1 to 0).
  const long ramp_cycles = std::lround(SupervisorConfig{}.ramp_s / kT);
  EXPECT_GE(static_cast<long>(n), 100 + ramp_cycles - 1);
  EXPECT_LE(static_cast<long>(n), 100 + ramp_cycles + 2);
  EXPECT_EQ(log[99].state, SupervisorState::kRunning);
  for (std::size_t k = 101; k + 1 < log.size(); ++k) {
    EXPECT_EQ(log[k].state, SupervisorState::kDisarming) << k;
    EXPECT_LE(log[k + 1].ramp_gain, log[k].ramp_gain) << k;
  }
  EXPECT_EQ(log.back().state, SupervisorState::kIdle);
  EXPECT_FALSE(log.back().command.drive_enable);
  // Further runs stop at once: the loop stays in the stop-after-disarm mode, idle.
  EXPECT_EQ(rig.loop->Run(-1), 0u);
  // Without disarm_at_end, Run stops after exactly the cycles asked for (another loop).
  Rig plain(InjectedFault::kNone, 4000);
  plain.RunTo(1000);
  EXPECT_EQ(plain.loop->Run(100), 100u);
  EXPECT_EQ(plain.loop->supervisor().state(), SupervisorState::kRunning);
}

TEST(DeviceRtLoop, CycleAllocatesNothing) {
  Rig rig(InjectedFault::kNone, 1000);  // the ring overflows: also without allocation
  rig.RunTo(500);
  test_support::AllocationCounter count;
  rig.loop->Run(20000);
  EXPECT_EQ(count.count(), 0);
  EXPECT_EQ(rig.loop->supervisor().state(), SupervisorState::kRunning);
  EXPECT_EQ(rig.loop->stats().log_overflows, 20500u - 1000u);
  EXPECT_EQ(rig.ring.overflows(), rig.loop->stats().log_overflows);
}

TEST(DeviceRtLoop, PeriodMismatchIsAConfigError) {
  FakeClock clock;
  Calibration cal;
  ScriptedBackend b(cal, &clock, kT);
  PassiveController c;
  SupervisorConfig sc;
  sc.sample_time_s = 0.001;
  try {
    RtLoop loop(clock, b, c, cal, sc, nullptr, RtLoopConfig{});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "supervisor.sample_time_s");
  }
  AdaptiveWeightedConfig cc = ShippedController();
  cc.sample_time_s = 0.001;  // a controller discretised for 1 kHz in a 500 Hz loop
  AdaptiveWeightedController fast(cc);
  try {
    RtLoop loop(clock, b, fast, cal, SupervisorConfig{}, nullptr, RtLoopConfig{});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "controller.sample_time_s");
  }
}

}  // namespace
}  // namespace activeseat
