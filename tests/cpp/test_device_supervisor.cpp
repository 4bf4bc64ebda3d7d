// The supervisor state machine, one check at a time, and its RT safety.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "common/config_error.hpp"
#include "device/daemon.hpp"
#include "device/supervisor.hpp"

namespace activeseat {
namespace {

// A clean, calibrated sample: stroke x, platform xb, all channels valid.
SensorSample Clean(std::uint32_t seq, double x = 0.0, double xb = 0.0) {
  SensorSample s;
  s.seq = seq;
  s.status = kStatusAllChannelsValid;
  s.platform_displacement_m = xb;
  s.seat_displacement_m = xb + x;
  return s;
}

// Drives a supervisor with fresh samples; keeps the sequence number.
struct Harness {
  explicit Harness(const SupervisorConfig& c = {}) : sup(c) {}
  SupervisorOutput Step(double u = 0.0, SupervisorRequest r = SupervisorRequest::kNone) {
    sample = Clean(seq++, x, xb);
    return StepWith(sample, u, r);
  }
  SupervisorOutput StepWith(const SensorSample& s, double u,
                            SupervisorRequest r = SupervisorRequest::kNone,
                            ReadStatus rs = ReadStatus::kOk, int missed = 0) {
    SupervisorInput in;
    in.sample = &s;
    in.read_status = rs;
    in.command_V = u;
    in.request = r;
    in.missed_cycles = missed;
    return sup.Step(in);
  }
  // Arms and steps until running.
  void Run(double u = 0.0) {
    Step(u, SupervisorRequest::kArm);
    for (int i = 0; i < 100000 && sup.state() != SupervisorState::kRunning; ++i) Step(u);
    ASSERT_EQ(sup.state(), SupervisorState::kRunning);
  }
  Supervisor sup;
  SensorSample sample;
  std::uint32_t seq = 100;
  double x = 0.0, xb = 0.0;
};

void ExpectSafe(const SupervisorOutput& o) {
  EXPECT_EQ(o.state, SupervisorState::kFault);
  EXPECT_FALSE(o.drive_enable);
  EXPECT_EQ(o.command_V, 0.0);
}

TEST(DeviceSupervisor, ArmRampsInAndDisarmRampsOutLinearly) {
  SupervisorConfig c;
  c.ramp_s = 0.1;  // 50 cycles at 2 ms
  c.slew_rate_V_per_s = INFINITY;
  Harness h(c);
  EXPECT_FALSE(h.Step(3.0).drive_enable);  // idle: no output
  SupervisorOutput o = h.Step(3.0, SupervisorRequest::kArm);
  EXPECT_EQ(o.state, SupervisorState::kArmed);
  EXPECT_TRUE(o.drive_enable);
  EXPECT_NEAR(o.command_V, 3.0 * 1.0 / 50.0, 1e-12);
  for (int k = 2; k <= 50; ++k) {
    o = h.Step(3.0);
    EXPECT_NEAR(o.command_V, 3.0 * std::min(1.0, k / 50.0), 1e-9) << k;
  }
  EXPECT_EQ(o.state, SupervisorState::kRunning);
  o = h.Step(3.0, SupervisorRequest::kDisarm);
  EXPECT_EQ(o.state, SupervisorState::kDisarming);
  EXPECT_NEAR(o.command_V, 3.0 * 49.0 / 50.0, 1e-9);
  for (int k = 0; k < 60 && o.state != SupervisorState::kIdle; ++k) o = h.Step(3.0);
  EXPECT_EQ(o.state, SupervisorState::kIdle);
  EXPECT_FALSE(o.drive_enable);
  EXPECT_EQ(o.command_V, 0.0);
}

TEST(DeviceSupervisor, ArmNeedsASampleAndResetNeedsAFault) {
  Supervisor s;
  SensorSample none;
  SupervisorInput in;
  in.sample = &none;
  in.read_status = ReadStatus::kNoNewSample;
  in.request = SupervisorRequest::kArm;
  SupervisorOutput o = s.Step(in);
  EXPECT_TRUE(o.request_refused);
  EXPECT_EQ(o.state, SupervisorState::kIdle);
  Harness h;
  EXPECT_TRUE(h.Step(0.0, SupervisorRequest::kReset).request_refused);
  EXPECT_FALSE(h.Step(0.0, SupervisorRequest::kArm).request_refused);
}

// Each check: one fault injected into a running supervisor gives the safe output in that same
// Step, the fault latches after the cause is gone, reset is refused while it persists and
// accepted once it is gone.
struct FaultCase {
  const char* name;
  std::uint32_t bit;
};

class SupervisorFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SupervisorFault, SafeInSameCycleLatchedAndResetOnlyWhenClear) {
  const FaultCase fc = GetParam();
  Harness h;
  h.Run(1.0);
  auto faulty = [&](SupervisorRequest r) {
    SensorSample s = Clean(h.seq++);
    ReadStatus rs = ReadStatus::kOk;
    double u = 1.0;
    int missed = 0;
    switch (fc.bit) {
      case kFaultEstop:
        s.status |= kStatusEstop;
        break;
      case kFaultDeviceWatchdog:
        s.status |= kStatusWatchdogBitten;
        break;
      case kFaultSensorInvalid:
        s.seat_displacement_m = NAN;
        s.status &= ~(kStatusChannelValid0 << kChannelSeatDisplacement);
        break;
      case kFaultSensorRange:
        s.platform_displacement_m = 0.06;  // stroke stays within limits
        s.seat_displacement_m = 0.06;
        break;
      case kFaultStroke:
        s.seat_displacement_m = 0.043;  // beyond the 42 mm hard limit
        break;
      case kFaultRate:
        s.seat_displacement_m = 0.010;  // 10 mm in one 2 ms cycle: 5 m/s > 1.5 m/s
        break;
      case kFaultCommand:
        u = NAN;
        break;
      case kFaultOverrun:
        missed = 11;  // more than max_overruns_per_window = 10
        break;
      case kFaultReadError:
        rs = ReadStatus::kError;
        break;
      case kFaultStale:
        rs = ReadStatus::kNoNewSample;
        break;
      default:
        break;
    }
    return h.StepWith(s, u, r, rs, missed);
  };
  SupervisorOutput o = faulty(SupervisorRequest::kNone);
  EXPECT_TRUE(o.faults & fc.bit) << fc.name << " faults=" << o.faults;
  ExpectSafe(o);
  EXPECT_TRUE(o.latched_faults & fc.bit);
  // A reset while the cause persists is refused (causes that are checked in the fault state).
  if (fc.bit & (kFaultEstop | kFaultSensorInvalid | kFaultSensorRange | kFaultStroke |
                kFaultReadError | kFaultStale)) {
    o = faulty(SupervisorRequest::kReset);
    EXPECT_TRUE(o.request_refused) << fc.name;
    ExpectSafe(o);
  }
  // Clean inputs again: the fault stays latched.
  for (int k = 0; k < 1000; ++k) ExpectSafe(h.Step(1.0));
  EXPECT_TRUE(h.sup.latched_faults() & fc.bit);
  // Reset with the cause gone: back to idle, latch cleared, output still 0 until armed.
  o = h.Step(1.0, SupervisorRequest::kReset);
  EXPECT_FALSE(o.request_refused) << fc.name;
  EXPECT_EQ(o.state, SupervisorState::kIdle);
  EXPECT_EQ(o.latched_faults, 0u);
  EXPECT_FALSE(o.drive_enable);
}

INSTANTIATE_TEST_SUITE_P(
    OneAtATime, SupervisorFault,
    ::testing::Values(FaultCase{"estop", kFaultEstop}, FaultCase{"watchdog", kFaultDeviceWatchdog},
                      FaultCase{"nan", kFaultSensorInvalid}, FaultCase{"range", kFaultSensorRange},
                      FaultCase{"stroke", kFaultStroke}, FaultCase{"command", kFaultCommand},
                      FaultCase{"overrun", kFaultOverrun}, FaultCase{"read", kFaultReadError},
                      FaultCase{"stale", kFaultStale}, FaultCase{"rate", kFaultRate}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(DeviceSupervisor, ResetIsRefusedWhileTheEstopIsHeld) {
  Harness h;
  h.Run();
  SensorSample s = Clean(h.seq++);
  s.status |= kStatusEstop;
  ExpectSafe(h.StepWith(s, 0.0));
  for (int k = 0; k < 10; ++k) {
    s.seq = h.seq++;
    const SupervisorOutput o = h.StepWith(s, 0.0, SupervisorRequest::kReset);
    EXPECT_TRUE(o.request_refused);
    ExpectSafe(o);
  }
  EXPECT_FALSE(h.Step(0.0, SupervisorRequest::kReset).request_refused);
}

TEST(DeviceSupervisor, RepeatedAndOldSequenceNumbersAreStale) {
  SupervisorConfig c;
  c.max_missed_samples = 2;
  Harness h(c);
  h.Run();
  const SensorSample last = h.sample;
  // The same sample again (a stuck device) counts as missed: 2 tolerated, the 3rd faults.
  EXPECT_NE(h.StepWith(last, 0.0).state, SupervisorState::kFault);
  SensorSample older = last;
  older.seq = last.seq - 5;  // an old (reordered) frame is not new either
  EXPECT_NE(h.StepWith(older, 0.0).state, SupervisorState::kFault);
  const SupervisorOutput o = h.StepWith(last, 0.0);
  EXPECT_TRUE(o.faults & kFaultStale);
  ExpectSafe(o);
}

TEST(DeviceSupervisor, SequenceGapsBeyondTheBudgetFault) {
  SupervisorConfig c;
  c.max_missed_samples = 2;
  Harness h(c);
  h.Run();
  h.seq += 2;  // two samples lost: tolerated
  EXPECT_NE(h.Step().state, SupervisorState::kFault);
  EXPECT_EQ(h.sup.stats().lost_samples, 2u);
  h.seq += 3;  // three lost: fault
  const SupervisorOutput o = h.Step();
  EXPECT_TRUE(o.faults & kFaultStale);
  // Sequence wrap-around is not a gap.
  Harness w(c);
  w.seq = 0xFFFFFFFEu;
  w.Run();
  EXPECT_EQ(w.sup.stats().lost_samples, 0u);
}

TEST(DeviceSupervisor, ConsecutiveOverrunsFault) {
  Harness h;  // max_consecutive_overruns = 2
  h.Run();
  SensorSample s = Clean(h.seq++);
  EXPECT_NE(h.StepWith(s, 0.0, SupervisorRequest::kNone, ReadStatus::kOk, 1).state,
            SupervisorState::kFault);
  s.seq = h.seq++;
  EXPECT_NE(h.StepWith(s, 0.0, SupervisorRequest::kNone, ReadStatus::kOk, 1).state,
            SupervisorState::kFault);
  s.seq = h.seq++;
  EXPECT_TRUE(h.StepWith(s, 0.0, SupervisorRequest::kNone, ReadStatus::kOk, 1).faults &
              kFaultOverrun);
}

TEST(DeviceSupervisor, SoftStrokeLimitOnlyPushesBack) {
  SupervisorConfig c;
  c.slew_rate_V_per_s = INFINITY;
  c.max_rate_per_s = {INFINITY, INFINITY, INFINITY, INFINITY};  // the test jumps the stroke
  Harness h(c);
  h.Run();
  h.x = 0.035;                       // beyond the 30 mm soft limit, extended
  SupervisorOutput o = h.Step(2.0);  // would extend further
  EXPECT_EQ(o.command_V, 0.0);
  EXPECT_TRUE(o.soft_limited);
  o = h.Step(-2.0);  // pulls back: allowed
  EXPECT_EQ(o.command_V, -2.0);
  h.x = -0.035;
  EXPECT_EQ(h.Step(-2.0).command_V, 0.0);
  EXPECT_EQ(h.Step(2.0).command_V, 2.0);
  EXPECT_EQ(h.sup.state(), SupervisorState::kRunning);
}

TEST(DeviceSupervisor, OutputNeverExceedsSaturationOrSlewForRandomCommands) {
  SupervisorConfig c;  // u_max 9.26 V, slew 5 V per cycle
  Harness h(c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  h.Run(0.0);
  double prev = h.Step(0.0).command_V;
  int sat = 0, slew = 0;
  for (int k = 0; k < 20000; ++k) {
    const SupervisorOutput o = h.Step(u(rng));
    ASSERT_LE(std::fabs(o.command_V), c.u_max_V);
    ASSERT_LE(std::fabs(o.command_V - prev), c.slew_rate_V_per_s * c.sample_time_s * (1 + 1e-12));
    sat += o.saturated;
    slew += o.slew_limited;
    prev = o.command_V;
  }
  EXPECT_GT(sat, 0);  // the random commands did exercise both limits
  EXPECT_GT(slew, 0);
}

TEST(DeviceSupervisor, StepAllocatesNothing) {
  Harness h;
  h.Run();
  test_support::AllocationCounter count;
  double sum = 0.0;
  for (int k = 0; k < 10000; ++k) sum += h.Step(std::sin(0.01 * k)).command_V;
  SensorSample s = Clean(h.seq++);
  s.status |= kStatusEstop;
  h.StepWith(s, 1.0);
  h.Step(0.0, SupervisorRequest::kReset);
  EXPECT_EQ(count.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(DeviceSupervisor, InvalidConfigIsNamed) {
  auto field = [](SupervisorConfig c) {
    try {
      Validate(c);
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("(none)");
  };
  SupervisorConfig c;
  c.stroke_hard_limit_m = c.stroke_soft_limit_m;
  EXPECT_EQ(field(c), "stroke_hard_limit_m");
  c = {};
  c.max_value[2] = c.min_value[2];
  EXPECT_EQ(field(c), "max_value[2]");
  c = {};
  c.max_rate_per_s[0] = NAN;
  EXPECT_EQ(field(c), "max_rate_per_s[0]");
  c = {};
  c.u_max_V = 0.0;
  EXPECT_EQ(field(c), "u_max_V");
  c = {};
  c.overrun_window_cycles = 0;
  EXPECT_EQ(field(c), "overrun_window_cycles");
  c = {};
  c.max_missed_samples = -1;
  EXPECT_EQ(field(c), "max_missed_samples");
  EXPECT_EQ(field(SupervisorConfig{}), "(none)");
}

// The fault-name table: each entry one distinct bit, together every bit up to the highest
// (kFaultLink), so no FaultBit goes without its name; FaultNames reads it and names others bitN.
TEST(Supervisor, EveryFaultBitHasOneName) {
  std::uint32_t seen = 0;
  for (const auto& [bit, name] : kFaultBitNames) {
    EXPECT_EQ(bit & (bit - 1), 0u) << name << " is not a single bit";
    EXPECT_EQ(seen & bit, 0u) << name << " repeats a bit";
    EXPECT_GT(std::string(name).size(), 0u);
    seen |= bit;
  }
  EXPECT_EQ(seen, (static_cast<std::uint32_t>(kFaultLink) << 1) - 1u);
  const std::vector<std::string> names = FaultNames(kFaultEstop | kFaultLink | (1u << 20));
  EXPECT_EQ(names, (std::vector<std::string>{"estop", "link", "bit20"}));
  EXPECT_TRUE(FaultNames(0).empty());
}

}  // namespace
}  // namespace activeseat
