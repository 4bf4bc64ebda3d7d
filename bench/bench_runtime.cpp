// Runtime controller cost: nanoseconds per Controller::Step, the work the rig daemon does once per
// sample (issue 4 goal: <= 100 ns). The sensor values are a recorded closed-loop run, not
// constants: 1024 consecutive 500 Hz samples (2.05 s) of the nonlinear 2-DOF plant under
// band-limited random platform motion (1 m/s² RMS) with the isolation design in the loop,
// replayed cyclically so the branches (saturation, slew, ρ) see real data. Each Step is called
// through the Controller interface, as the simulator and the daemon call it.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "controller_files/controller_file.hpp"
#include "plant/plant_params.hpp"
#include "plant/random_excitation.hpp"
#include "plant/scissor.hpp"
#include "plant/seat_plant.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "sim/controller.hpp"
#include "sim/simulator.hpp"
#include "synthesis/design_spec.hpp"

namespace activeseat {
namespace {

constexpr int kNumSamples = 1024;  // a power of two: the index wraps with a mask
constexpr double kTs = 0.002;

// The isolation design's gain on IsolationDesignSpec(paper_nominal) (the cvxpy reference of
// tests/cpp/test_controller_design.cpp): [V/m, V·s/m, V·s²/m, V/m].
constexpr std::array<double, 4> kIsolationK = {0.64912, 5.25472, -35.4403, -0.000227};

AdaptiveWeightedConfig IsolationConfig() {
  return AdaptiveWeightedConfigFromSpec(IsolationDesignSpec(PlantParams{}), kIsolationK, kTs);
}

// The recorded sensor samples (computed once, outside every timed region).
const std::vector<SensorSignals>& Samples() {
  static const std::vector<SensorSignals> samples = [] {
    const SeatPlant plant(PlantParams{});  // paper_nominal defaults, τ̄ = 10 ms
    BandLimitedRandomParams ep;
    ep.rms_acceleration_m_per_s2 = 1.0;
    ep.duration_s = 4.0 + kNumSamples * kTs;
    ep.seed = 11;
    const BandLimitedRandomExcitation exc(ep);
    AdaptiveWeightedController ctrl(IsolationConfig());
    SimulationOptions opt;
    opt.sample_time_s = kTs;
    const SimulationResult r = Simulate(plant, exc, ctrl, opt);
    std::vector<SensorSignals> out;
    if (r.status != SimulationStatus::kOk) return out;
    const long first = static_cast<long>(r.time.size()) - kNumSamples - 1;  // skip the start
    for (long i = first; i < first + kNumSamples; ++i) {
      SensorSignals s;
      s.time_s = r.time[i];
      s.sample_time_s = kTs;
      s.platform_displacement_m = r.signals(i, kSigPlatformDisplacement);
      s.seat_displacement_m = r.signals(i, kSigSeatDisplacement);
      s.seat_acceleration_m_per_s2 = r.signals(i, kSigSeatAcceleration);
      s.driver_acceleration_m_per_s2 = r.signals(i, kSigDriverAcceleration);
      out.push_back(s);
    }
    return out;
  }();
  return samples;
}

void RunSteps(benchmark::State& state, std::unique_ptr<Controller> controller) {
  const std::vector<SensorSignals>& samples = Samples();
  if (samples.size() != static_cast<size_t>(kNumSamples)) {
    state.SkipWithError("recording the sensor samples failed");
    return;
  }
  Controller* c = controller.get();
  benchmark::DoNotOptimize(c);  // no devirtualisation: call through the interface
  c->Reset();
  int k = 0;
  long saturated = 0;
  for (auto _ : state) {
    const ControlOutput out = c->Step(samples[k]);
    benchmark::DoNotOptimize(out);
    saturated += out.status != ControlStatus::kOk;
    k = (k + 1) & (kNumSamples - 1);
  }
  state.SetItemsProcessed(state.iterations());
  // Fraction of steps whose status was not kOk (saturated or, never expected here, invalid).
  state.counters["not_ok"] =
      benchmark::Counter(static_cast<double>(saturated) /
                         static_cast<double>(std::max<int64_t>(1, state.iterations())));
}

void BM_Step_AdaptiveWeighted_VariantB(benchmark::State& s) {
  RunSteps(s, std::make_unique<AdaptiveWeightedController>(IsolationConfig()));
}

void BM_Step_FixedWeight_VariantB(benchmark::State& s) {
  AdaptiveWeightedConfig cfg = IsolationConfig();
  cfg.adaptive_rho = false;  // ρ ≡ fixed_rho = 1
  RunSteps(s, std::make_unique<AdaptiveWeightedController>(cfg));
}

void BM_Step_AdaptiveWeighted_VariantB_Friction(benchmark::State& s) {
  AdaptiveWeightedConfig cfg = IsolationConfig();
  const ScissorParams sp;
  // f̂_c = 40 N (the isolation study's value, see the config's doc) over k_u(h0).
  cfg.friction_compensation_V = 40.0 / Scissor(sp).ForceGain(sp.h0_m);
  RunSteps(s, std::make_unique<AdaptiveWeightedController>(cfg));
}

void BM_Step_AdaptiveWeighted_VariantA(benchmark::State& s) {
  // Variant A re-evaluates the filter pole e^{−k2ρω_cT} every sample (one expm1 more).
  AdaptiveWeightedConfig cfg = IsolationConfig();
  cfg.filter_variant = FilterVariant::kA;
  RunSteps(s, std::make_unique<AdaptiveWeightedController>(cfg));
}

// The scheduled law of issue 13, K(σ) = σ·K + (1 − σ)·K_stroke with σ = exp(−(|s|/b)^p): the
// shipped data/controllers/scheduled.toml gains (rounded), on the stopping point or on x.
AdaptiveWeightedConfig ScheduledConfig(GainSchedule schedule) {
  AdaptiveWeightedConfig cfg = AdaptiveWeightedConfigFromSpec(
      IsolationDesignSpec(PlantParams{}), {-5.80606, -11.5012, -22.6541, -0.00818097}, kTs);
  cfg.gain_schedule = schedule;
  cfg.K_stroke = {-90.1579, -25.5059, -40.6757, 0.00350685};
  return cfg;
}

void BM_Step_Scheduled_StoppingPoint(benchmark::State& s) {
  RunSteps(s, std::make_unique<AdaptiveWeightedController>(
                  ScheduledConfig(GainSchedule::kStoppingPoint)));
}

void BM_Step_Scheduled_Deformation(benchmark::State& s) {
  RunSteps(
      s, std::make_unique<AdaptiveWeightedController>(ScheduledConfig(GainSchedule::kDeformation)));
}

void BM_Step_DeformationFeedback_Skyhook(benchmark::State& s) {
  DeformationFeedbackParams p;
  p.k_skyhook_V_s_per_m = -15.0;  // k_x = k_ẋ = 0: the skyhook baseline
  RunSteps(s, std::make_unique<DeformationFeedbackController>(p));
}

void BM_Step_Passive(benchmark::State& s) { RunSteps(s, std::make_unique<PassiveController>()); }

BENCHMARK(BM_Step_AdaptiveWeighted_VariantB)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_FixedWeight_VariantB)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_AdaptiveWeighted_VariantB_Friction)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_AdaptiveWeighted_VariantA)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_Scheduled_StoppingPoint)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_Scheduled_Deformation)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_DeformationFeedback_Skyhook)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Step_Passive)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace activeseat
