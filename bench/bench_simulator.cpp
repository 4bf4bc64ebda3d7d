// Simulator throughput: 100 s of the full nonlinear 2-DOF plant (scissor, friction, Bouc–Wen,
// 10 ms delay, 30 Hz actuator low-pass, end stops) with a 500 Hz state-feedback controller.
// The "x_realtime" counter is simulated seconds per wall-clock second on one core.
#include <benchmark/benchmark.h>

#include "plant/random_excitation.hpp"
#include "plant/seat_plant.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

constexpr double kDuration = 100.0;

const BandLimitedRandomExcitation& Excitation100s() {
  static const BandLimitedRandomExcitation exc([] {
    BandLimitedRandomParams p;
    p.rms_acceleration_m_per_s2 = 1.0;
    p.duration_s = kDuration;
    p.seed = 7;
    return p;
  }());
  return exc;
}

DeformationFeedbackController MakeController() {
  DeformationFeedbackParams cp;
  cp.k_x_V_per_m = 20.0;
  cp.k_xdot_V_s_per_m = -8.0;
  cp.k_skyhook_V_s_per_m = -15.0;
  return DeformationFeedbackController(cp);
}

void Run(benchmark::State& state, FrictionModel friction, IntegratorKind kind, int substeps) {
  PlantParams p;  // paper_nominal defaults: scissor, Bouc–Wen, 30 Hz low-pass, τ̄ = 10 ms
  p.friction.model = friction;
  const SeatPlant plant(p);
  const auto& exc = Excitation100s();
  DeformationFeedbackController ctrl = MakeController();
  SimulationOptions opt;
  opt.integrator = kind;
  opt.substeps = substeps;
  opt.t_end_s = kDuration;
  long steps = 0;
  for (auto _ : state) {
    SimulationResult r = Simulate(plant, exc, ctrl, opt);
    if (r.status != SimulationStatus::kOk) state.SkipWithError(r.message.c_str());
    steps = r.num_steps;
    benchmark::DoNotOptimize(r.signals.data());
  }
  state.counters["x_realtime"] =
      benchmark::Counter(kDuration, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["steps"] = static_cast<double>(steps);
}

void BM_Rk4_SmoothFriction(benchmark::State& s) {
  Run(s, FrictionModel::kSmooth, IntegratorKind::kFixedStepRk4, 8);
}
void BM_Rk4_StickSlip(benchmark::State& s) {
  Run(s, FrictionModel::kStickSlip, IntegratorKind::kFixedStepRk4, 8);
}
void BM_Rk4_SmoothFriction_4substeps(benchmark::State& s) {
  Run(s, FrictionModel::kSmooth, IntegratorKind::kFixedStepRk4, 4);
}
void BM_Cvode_SmoothFriction(benchmark::State& s) {
  Run(s, FrictionModel::kSmooth, IntegratorKind::kCvode, 8);
}

BENCHMARK(BM_Rk4_SmoothFriction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rk4_StickSlip)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rk4_SmoothFriction_4substeps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Cvode_SmoothFriction)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace activeseat
