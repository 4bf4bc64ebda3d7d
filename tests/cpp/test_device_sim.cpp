// The sim backend in the RT loop, checked against the simulator (a second implementation of the
// same sampled-data loop), and closed-loop with the shipped controller: stable, bounded stroke.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "controller_files/controller_file.hpp"
#include "device/rt_loop.hpp"
#include "device/sim_backend.hpp"
#include "plant/random_excitation.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

AdaptiveWeightedConfig ShippedController() {
  return LoadControllerFile(std::string(ACTIVESEAT_DATA_DIR) + "/controllers/default.toml")
      .controller;
}

BandLimitedRandomParams Road() {
  BandLimitedRandomParams p;  // 1.5 m/s² r.m.s., 1–10 Hz: platform within the ±50 mm sensor
  p.low_frequency_hz = 1.0;
  p.duration_s = 10.0;
  p.seed = 11;
  return p;
}

// Runs `cycles` cycles of the sim backend in an RtLoop on a FakeClock; arms before cycle 0.
std::vector<LogRecord> RunLoop(const SimBackendConfig& bc, const Excitation& exc,
                               const SupervisorConfig& sc, long cycles) {
  SimBackend backend(bc, exc);
  Calibration cal(bc.calibration);
  AdaptiveWeightedController ctrl(ShippedController());
  FakeClock clock;
  LogRing<LogRecord> ring(static_cast<std::size_t>(cycles));
  RtLoop loop(clock, backend, ctrl, cal, sc, &ring, RtLoopConfig{});
  EXPECT_TRUE(backend.Configure().ok());
  EXPECT_TRUE(backend.Activate().ok());
  loop.Request(SupervisorRequest::kArm);
  loop.Run(cycles);
  EXPECT_TRUE(backend.Deactivate().ok());
  EXPECT_EQ(backend.held_command_V(), 0.0);  // deactivate left the DAC at the safe value
  std::vector<LogRecord> log;
  LogRecord r;
  while (ring.pop(r)) log.push_back(r);
  EXPECT_EQ(ring.overflows(), 0u);
  return log;
}

TEST(DeviceSim, LoopReproducesTheSimulatorWithIdealConverters) {
  const PlantParams plant;  // paper_nominal defaults
  const BandLimitedRandomExcitation exc(Road());
  // Reference: Simulate, same plant, excitation, controller and delay (τ̄ = 10 ms).
  AdaptiveWeightedController ref_ctrl(ShippedController());
  const SimulationResult ref = Simulate(SeatPlant(plant), exc, ref_ctrl);
  ASSERT_EQ(ref.status, SimulationStatus::kOk);
  // The device loop with near-ideal converters and a transparent supervisor.
  SimBackendConfig bc;
  bc.plant = plant;
  for (auto& ch : bc.calibration.channels) ch.adc_volts_per_count = 4e-9;  // int32 up to 8.5 V
  bc.calibration.output.dac_volts_per_count = 1e-8;
  bc.calibration.output.dac_min_counts = -2000000000;
  bc.calibration.output.dac_max_counts = 2000000000;
  SupervisorConfig sc;
  sc.ramp_s = 0.0;
  sc.u_max_V = 20.0;
  sc.slew_rate_V_per_s = INFINITY;
  const long n = static_cast<long>(ref.time.size()) - 1;
  const std::vector<LogRecord> log = RunLoop(bc, exc, sc, n);
  ASSERT_EQ(static_cast<long>(log.size()), n);
  double peak_x = 0.0, peak_u = 0.0, err_x = 0.0, err_u = 0.0;
  for (long k = 0; k < n; ++k) {
    ASSERT_EQ(log[k].state, SupervisorState::kRunning) << k;
    peak_x = std::max(peak_x, std::fabs(ref.signals(k, kSigDeformation)));
    peak_u = std::max(peak_u, std::fabs(ref.signals(k, kSigCommand)));
    err_x = std::max(err_x, std::fabs(log[k].sample.stroke_m() - ref.signals(k, kSigDeformation)));
    err_u = std::max(err_u, std::fabs(log[k].command.command_V - ref.signals(k, kSigCommand)));
  }
  EXPECT_GT(peak_x, 1e-3);  // the test is not trivial: the seat moves and the controller acts
  EXPECT_GT(peak_u, 0.1);
  EXPECT_LT(err_x, 1e-6 * peak_x) << "peak " << peak_x;
  EXPECT_LT(err_u, 1e-5 * peak_u) << "peak " << peak_u;
}

TEST(DeviceSim, ShippedControllerClosedLoopIsStableAndBounded) {
  const BandLimitedRandomExcitation exc(Road());
  SimBackendConfig bc;  // 16-bit converters, default supervisor (ramped arm, slew limit)
  const long n = static_cast<long>(13.0 / bc.sample_time_s);  // 10 s road, then 3 s at rest
  const std::vector<LogRecord> log = RunLoop(bc, exc, SupervisorConfig{}, n);
  ASSERT_EQ(static_cast<long>(log.size()), n);
  const EndStopParams es;
  double peak_x = 0.0, peak_u = 0.0;
  for (long k = 0; k < n; ++k) {
    ASSERT_EQ(log[k].faults, 0u) << k;
    ASSERT_NE(log[k].state, SupervisorState::kFault) << k;
    ASSERT_EQ(log[k].sample.seq, static_cast<std::uint32_t>(k));
    peak_x = std::max(peak_x, std::fabs(log[k].sample.stroke_m()));
    peak_u = std::max(peak_u, std::fabs(log[k].command.command_V));
  }
  EXPECT_LT(peak_x, es.x_max_m);  // the stroke constraint (4) of the design holds
  EXPECT_GT(peak_u, 0.1);         // the controller was acting
  // Stable: with the platform at rest the seat settles (the last second moves < 0.2 mm).
  double lo = INFINITY, hi = -INFINITY;
  for (long k = n - 500; k < n; ++k) {
    lo = std::min(lo, log[k].sample.stroke_m());
    hi = std::max(hi, log[k].sample.stroke_m());
  }
  EXPECT_LT(hi - lo, 2e-4);
}

TEST(DeviceSim, BackendCycleAllocatesNothing) {
  const BandLimitedRandomExcitation exc(Road());
  SimBackendConfig bc;
  SimBackend backend(bc, exc);
  Calibration cal(bc.calibration);
  AdaptiveWeightedController ctrl(ShippedController());
  FakeClock clock;
  LogRing<LogRecord> ring(100);
  RtLoop loop(clock, backend, ctrl, cal, SupervisorConfig{}, &ring, RtLoopConfig{});
  ASSERT_TRUE(backend.Configure().ok());
  ASSERT_TRUE(backend.Activate().ok());
  loop.Request(SupervisorRequest::kArm);
  loop.Run(10);
  test_support::AllocationCounter count;
  loop.Run(3000);
  EXPECT_EQ(count.count(), 0);
  EXPECT_EQ(loop.supervisor().state(), SupervisorState::kRunning);
}

// Issue 18 item 7: a plant that diverged (here: forced into a state that leaves the scissor's
// range within one period) faults the supervisor with read_error, and the fault persists while
// the plant model is broken; the operator's reset brings the sim plant back to rest in the same
// cycle (allocation-free), so the reset clears the fault and the seat can be armed again.
TEST(DeviceSim, ResetBringsADivergedPlantBackToRestAndClearsTheFault) {
  const BandLimitedRandomExcitation exc(Road());
  SimBackendConfig bc;
  bc.initial_state[kDeformationRate] = 1e3;  // 2 m per period: out of the scissor's range
  SimBackend backend(bc, exc);
  Calibration cal(bc.calibration);
  AdaptiveWeightedController ctrl(ShippedController());
  FakeClock clock;
  LogRing<LogRecord> ring(4096);
  RtLoop loop(clock, backend, ctrl, cal, SupervisorConfig{}, &ring, RtLoopConfig{});
  ASSERT_TRUE(backend.Configure().ok());
  ASSERT_TRUE(backend.Activate().ok());
  loop.Run(20);
  EXPECT_FALSE(backend.healthy());
  EXPECT_EQ(loop.supervisor().state(), SupervisorState::kFault);
  EXPECT_NE(loop.supervisor().latched_faults() & kFaultReadError, 0u);
  EXPECT_GT(loop.stats().read_errors, 0u);
  const std::uint32_t last_seq = loop.RunCycle().sample.seq;  // the last good sample's
  EXPECT_EQ(backend.plant_resets(), 0u);

  loop.Request(SupervisorRequest::kReset);
  LogRecord r;
  {
    test_support::AllocationCounter count;
    r = loop.RunCycle();
    EXPECT_EQ(count.count(), 0);
  }
  EXPECT_TRUE(backend.healthy());
  EXPECT_EQ(backend.plant_resets(), 1u);
  EXPECT_EQ(loop.stats().backend_resets, 1u);
  EXPECT_EQ(r.read_status, ReadStatus::kOk);
  EXPECT_EQ(r.state, SupervisorState::kIdle);
  EXPECT_EQ(r.latched_faults, 0u);
  EXPECT_EQ(r.sample.seq, last_seq + 1);  // the sample clock went on
  EXPECT_EQ(backend.held_command_V(), 0.0);
  // At rest after one period from rest: the stroke is a small fraction of a millimetre.
  EXPECT_LT(std::fabs(backend.state()[kDeformation]), 1e-3);

  // The rig is usable again: idle for a while, then armed and running without a fault.
  loop.Run(250);
  EXPECT_EQ(loop.supervisor().state(), SupervisorState::kIdle);
  loop.Request(SupervisorRequest::kArm);
  loop.Run(1500);
  EXPECT_EQ(loop.supervisor().state(), SupervisorState::kRunning);
  EXPECT_EQ(loop.supervisor().latched_faults(), 0u);
  EXPECT_TRUE(backend.healthy());
  EXPECT_LT(std::fabs(backend.state()[kDeformation]), bc.plant.scissor.arm_length_m);
  EXPECT_EQ(backend.plant_resets(), 1u);
  // A reset request in a state without a fault does not reset the plant.
  loop.Request(SupervisorRequest::kReset);
  loop.RunCycle();
  EXPECT_EQ(backend.plant_resets(), 1u);
  EXPECT_EQ(loop.supervisor().state(), SupervisorState::kRunning);
}

TEST(DeviceSim, RealClockSmokeRunRecordsJitterWithoutJudgingIt) {
  // 0.5 s at 500 Hz on CLOCK_MONOTONIC. The statistics are recorded, never asserted against a
  // bound (CI machines wake several ms late); only their bookkeeping is checked.
  const BandLimitedRandomExcitation exc(Road());
  SimBackendConfig bc;
  SimBackend backend(bc, exc);
  Calibration cal(bc.calibration);
  AdaptiveWeightedController ctrl(ShippedController());
  MonotonicClock clock;
  SupervisorConfig sc;
  sc.max_consecutive_overruns = 1000000;  // a loaded machine must not fault the smoke run
  sc.max_overruns_per_window = 1000000;
  RtLoop loop(clock, backend, ctrl, cal, sc, nullptr, RtLoopConfig{});
  ASSERT_TRUE(backend.Configure().ok());
  ASSERT_TRUE(backend.Activate().ok());
  loop.Request(SupervisorRequest::kArm);
  EXPECT_EQ(loop.Run(250), 250u);
  const RtLoopStats& st = loop.stats();
  std::uint64_t total = 0;
  for (auto n : st.jitter_histogram) total += n;
  EXPECT_EQ(total, 250u);
  EXPECT_EQ(st.cycles, 250u);
  // The maximum is one cycle's latency: it lies in the highest non-empty bin of the histogram,
  // and it is > 0 (a real clock wakes a little late, at least by the time of the wake-up itself).
  const std::int64_t bin = RtLoopConfig{}.jitter_bin_ns;
  int top = kJitterBins - 1;
  while (top > 0 && st.jitter_histogram[top] == 0) --top;
  EXPECT_GT(st.max_latency_ns, 0);
  EXPECT_GE(st.max_latency_ns, top * bin);
  if (top < kJitterBins - 1) EXPECT_LT(st.max_latency_ns, (top + 1) * bin);
  // Overruns are counted exactly when some cycle woke one period late or more.
  const std::int64_t period_ns = 2000000;
  EXPECT_EQ(st.overrun_events > 0, st.max_latency_ns >= period_ns) << st.max_latency_ns;
  EXPECT_GE(st.missed_cycles, st.overrun_events);
  std::printf("real clock, 250 cycles: max latency %lld ns, %llu overruns\n",
              static_cast<long long>(st.max_latency_ns),
              static_cast<unsigned long long>(st.overrun_events));
  EXPECT_NE(loop.supervisor().state(), SupervisorState::kFault);
}

TEST(DeviceSim, InvalidConfigIsNamed) {
  const BandLimitedRandomExcitation exc(Road());
  SimBackendConfig bc;
  bc.plant.driver_seat.m_d_kg = -1.0;
  try {
    SimBackend b(bc, exc);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "plant.driver_seat.m_d_kg");
    EXPECT_EQ(std::string(e.what()).find("plant.driver_seat.m_d_kg = -1"), 0u) << e.what();
  }
  bc = {};
  bc.delay_s = 1.0;
  EXPECT_THROW(SimBackend(bc, exc), ConfigError);
  bc = {};
  bc.substeps = 0;
  EXPECT_THROW(SimBackend(bc, exc), ConfigError);
}

}  // namespace
}  // namespace activeseat
