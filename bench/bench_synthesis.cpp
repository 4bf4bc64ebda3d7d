// Benchmarks of the Theorem 2 synthesis (cpp/synthesis/theorem2.*): one robust solve over the full
// 32-vertex box (n = 4, 20×20 blocks) and over the nominal ρ-only pair, at fixed γ and ε = 1.
// The cvxpy twin of the same problem is timed by bench/bench_synthesis_vs_cvxpy.py. The _Ipm
// entries solve the same problems with the Eigen interior-point backend (SdpBackend::kIpm); the
// counter sdp_ms is the time inside the SDP solve (the rest is the LMI assembly and checks), and
// phi_margin the verified worst margin min_i −λ_max(Φ̄_i), which both backends must agree on.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>

#include "plant/plant_params.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

void RunTheorem2(benchmark::State& state, const DesignSpec& spec, SdpBackend backend) {
  const PlantParams plant;
  SdpOptions options;
  options.backend = backend;
  for (auto _ : state) {
    SynthesisResult r = SolveTheorem2(plant, spec, 2.0, 1.0, options);
    benchmark::DoNotOptimize(r.K);
    if (!r.feasible()) state.SkipWithError(r.message.c_str());
    double worst = std::numeric_limits<double>::infinity();
    for (const SynthesisMargin& m : r.margins)
      if (m.name.rfind("phi", 0) == 0) worst = std::min(worst, m.margin);
    state.counters["iterations"] = r.iterations;
    state.counters["sdp_ms"] = 1e3 * r.solve_time_s;
    state.counters["phi_margin"] = worst;
  }
}

void BM_Theorem2_Box32(benchmark::State& state) {
  RunTheorem2(state, DesignSpecFromPlant(PlantParams{}), SdpBackend::kDsdp);
}

void BM_Theorem2_Nominal2(benchmark::State& state) {
  RunTheorem2(state, NominalDesignSpec(PlantParams{}), SdpBackend::kDsdp);
}

void BM_Theorem2_Box32_Ipm(benchmark::State& state) {
  RunTheorem2(state, DesignSpecFromPlant(PlantParams{}), SdpBackend::kIpm);
}

void BM_Theorem2_Nominal2_Ipm(benchmark::State& state) {
  RunTheorem2(state, NominalDesignSpec(PlantParams{}), SdpBackend::kIpm);
}

}  // namespace
}  // namespace activeseat

BENCHMARK(activeseat::BM_Theorem2_Box32)->Unit(benchmark::kMillisecond);
BENCHMARK(activeseat::BM_Theorem2_Box32_Ipm)->Unit(benchmark::kMillisecond);
BENCHMARK(activeseat::BM_Theorem2_Nominal2)->Unit(benchmark::kMillisecond);
BENCHMARK(activeseat::BM_Theorem2_Nominal2_Ipm)->Unit(benchmark::kMillisecond);
