// A posteriori checks of one gain over the full 32-vertex box of math.md §3.5 (τ̄ = 10 ms): the
// rightmost root on an 11-point τ grid, the H∞ sweep at τ̄ (Arg 0) or on the whole grid (Arg 1,
// the default) and the worst-case peaks at τ̄ and 0.
// Also the three stages on their own, per vertex.
#include <benchmark/benchmark.h>

#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/posterior_check.hpp"

namespace activeseat {
namespace {

const Eigen::RowVector4d kGain(52.07, -23.94, -0.8065, 0.0047);

void BM_CheckPosterior_32Vertices(benchmark::State& state) {
  const DesignSpec spec;  // full box
  PosteriorCheckOptions o;
  o.gamma = 2.0;
  o.hinf_on_tau_grid = state.range(0) != 0;
  PosteriorCheckResult r;
  for (auto _ : state) {
    r = CheckPosterior(kGain, spec, o);
    benchmark::DoNotOptimize(r.max_hinf);
  }
  state.counters["vertices"] = static_cast<double>(r.vertices.size());
  state.counters["stability_ms"] = 1e3 * r.stability_time_s;
  state.counters["hinf_ms"] = 1e3 * r.hinf_time_s;
  state.counters["peak_ms"] = 1e3 * r.peak_time_s;
}

// The seat closed loop at one vertex (ρ = ρ_max, heaviest driver), scaled system.
DelaySystem SeatLoop() {
  const DesignSpec spec;
  const Vertex v = EnumerateVertices(spec).back();
  const Eigen::RowVector4d Ks = ScaleGain(kGain, spec);
  DelaySystem s;
  s.A0 = v.scaled.A;
  s.A1 = v.scaled.B * Ks;
  s.E = v.scaled.E;
  s.C0 = v.scaled.C;
  return s;
}

void BM_RightmostRoot_OneDelay(benchmark::State& state) {
  const DelaySystem s = SeatLoop();
  for (auto _ : state) benchmark::DoNotOptimize(DelayRightmostRoot(s.A0, s.A1, 0.01).real);
}

void BM_HinfSweep_OneDelay(benchmark::State& state) {
  const DelaySystem s = SeatLoop();
  for (auto _ : state) benchmark::DoNotOptimize(DelayHinfNorm(s, 0.01).norm);
}

void BM_EnergyToPeak_OneDelay(benchmark::State& state) {
  DelaySystem s = SeatLoop();
  const DesignSpec spec;
  s.C0.resize(2, 4);
  s.C0.row(0) = ScaleGain(kGain, spec);
  s.C0.row(1) = EnumerateVertices(spec).back().scaled.C_x;
  const double alpha = -DelayRightmostRoot(s.A0, s.A1, 0.01).real;
  EnergyToPeakResult r;
  for (auto _ : state) {
    r = DelayEnergyToPeak(s, 0.01, spec.w_max, alpha);
    benchmark::DoNotOptimize(r.peak.data());
  }
  state.counters["horizon_s"] = r.horizon_s;
  state.counters["step_us"] = 1e6 * r.step_s;
}

BENCHMARK(BM_CheckPosterior_32Vertices)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RightmostRoot_OneDelay)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HinfSweep_OneDelay)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EnergyToPeak_OneDelay)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace activeseat
