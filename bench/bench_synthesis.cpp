// Benchmarks of the Theorem 2 synthesis (cpp/synthesis/theorem2.*): one robust solve over the full
// 32-vertex box (n = 4, 20×20 blocks) and over the nominal ρ-only pair, at fixed γ and ε = 1.
// The cvxpy twin of the same problem is timed by bench/bench_synthesis_vs_cvxpy.py.
#include <benchmark/benchmark.h>

#include "plant/plant_params.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

void BM_Theorem2_Box32(benchmark::State& state) {
  const PlantParams plant;
  const DesignSpec spec = DesignSpecFromPlant(plant);
  for (auto _ : state) {
    SynthesisResult r = SolveTheorem2(plant, spec, 2.0, 1.0);
    benchmark::DoNotOptimize(r.K);
    if (!r.feasible()) state.SkipWithError(r.message.c_str());
    state.counters["iterations"] = r.iterations;
  }
}

void BM_Theorem2_Nominal2(benchmark::State& state) {
  const PlantParams plant;
  const DesignSpec spec = NominalDesignSpec(plant);
  for (auto _ : state) {
    SynthesisResult r = SolveTheorem2(plant, spec, 2.0, 1.0);
    benchmark::DoNotOptimize(r.K);
    if (!r.feasible()) state.SkipWithError(r.message.c_str());
    state.counters["iterations"] = r.iterations;
  }
}

}  // namespace
}  // namespace activeseat

BENCHMARK(activeseat::BM_Theorem2_Box32)->Unit(benchmark::kMillisecond);
BENCHMARK(activeseat::BM_Theorem2_Nominal2)->Unit(benchmark::kMillisecond);
