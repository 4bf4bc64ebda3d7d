// Tests of the Theorem 2 synthesis (cpp/synthesis/theorem2.*, math.md §3.4) against the
// independent cvxpy/CLARABEL reference tests/python/lmi_reference.py. Every feasible answer is
// re-checked here with Eigen (closed-loop eigenvalues, recomputed LMI margins).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <string>

#include "plant/plant_params.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

// γ_min of the nominal (ρ-only, 2-vertex) design at ε = 1, from the independent cvxpy reference:
// tests/python/lmi_reference.py (gamma_min(nominal_spec(), eps_grid=[1.0])) with the math.md §5
// defaults (τ̄ = 10 ms, w_max = 0.05, ρ ∈ [0.1, 1], S = diag(0.04, 0.4, 1, 1), W = diag(1, 10)).
constexpr double kReferenceNominalGammaMinEps1 = 1.4812;

DesignSpec NominalEps1() {
  DesignSpec spec = NominalDesignSpec(PlantParams{});
  spec.epsilon_grid = {1.0};
  return spec;
}

// One MinimizeGamma run shared by the tests (a few dozen small SDPs).
const SynthesisResult& NominalGammaMin() {
  static const SynthesisResult r = MinimizeGamma(PlantParams{}, NominalEps1());
  return r;
}

TEST(Theorem2, SpecMatchesTheReferenceDefaults) {
  const DesignSpec spec = NominalEps1();
  EXPECT_DOUBLE_EQ(spec.tau_bar_s, 0.010);
  EXPECT_DOUBLE_EQ(spec.w_max, 0.05);
  const Interval rho = RhoBounds(spec);
  EXPECT_DOUBLE_EQ(rho.min, 0.1);
  EXPECT_DOUBLE_EQ(rho.max, 1.0);
  EXPECT_EQ(EnumerateVertices(spec).size(), 2u);
}

TEST(Theorem2, NominalGammaMinMatchesCvxpyReference) {
  const SynthesisResult& r = NominalGammaMin();
  ASSERT_EQ(r.status, SynthesisStatus::kFeasible) << r.message;
  EXPECT_EQ(r.vertex_count, 2);
  EXPECT_DOUBLE_EQ(r.epsilon, 1.0);
  EXPECT_NEAR(r.gamma, kReferenceNominalGammaMinEps1, 0.01 * kReferenceNominalGammaMinEps1)
      << r.message;
  RecordProperty("gamma_min", std::to_string(r.gamma));
  std::printf("nominal gamma_min(eps=1) = %.5f, %d solves, %.3f s, %d iterations\n  %s\n", r.gamma,
              r.solve_count, r.solve_time_s, r.iterations, r.message.c_str());
}

TEST(Theorem2, GainStabilisesDelayFreeLoopAndMarginsAreStrict) {
  const SynthesisResult& r = NominalGammaMin();
  ASSERT_EQ(r.status, SynthesisStatus::kFeasible) << r.message;
  ASSERT_TRUE(r.K.allFinite());
  const DesignSpec spec = NominalEps1();
  for (const Vertex& v : EnumerateVertices(spec)) {
    const Eigen::Matrix4d Acl = v.system.A + v.system.B * r.K;  // unscaled, u = K x
    const Eigen::Vector4cd eig = Acl.eigenvalues();
    for (int k = 0; k < 4; ++k)
      EXPECT_LT(eig(k).real(), 0.0) << "rho = " << v.point.rho << ", eigenvalue " << eig(k);
  }
  // Margins in the LmiMargin convention: −λ_max(M) for M ≺ 0, λ_min(M) for M ≻ 0; all > 0, i.e.
  // every Φ̄_i and (33) has a negative largest eigenvalue, X and Z̄ a positive smallest one.
  ASSERT_EQ(r.margins.size(), 2u + 2u + 2u);  // X, Zbar, phi[0..1], u_max, x_max
  for (const SynthesisMargin& m : r.margins) EXPECT_GT(m.margin, 0.0) << m.name;
  // (33) in Theorem 1's reading, recomputed from K: β·K̃XK̃ᵀ ≤ u_max² and β·(C̃_x X C̃_xᵀ) ≤ x_max².
  const double beta = r.gamma * r.gamma * spec.w_max;
  const Eigen::RowVector4d Ks = ScaleGain(r.K, spec);
  EXPECT_LE(beta * (Ks * r.X * Ks.transpose())(0, 0), UMax(spec) * UMax(spec));
  const Eigen::RowVector4d Cx = EnumerateVertices(spec).front().scaled.C_x;
  EXPECT_LE(beta * (Cx * r.X * Cx.transpose())(0, 0), spec.x_max_m * spec.x_max_m);
}

TEST(Theorem2, RhoMinZeroIsRejectedAndAbsurdGammaIsInfeasible) {
  DesignSpec bad = NominalEps1();
  bad.a_rho = 0.0;  // ρ_min → 0: rejected by Validate (uncontrollable filter integrator)
  EXPECT_ANY_THROW(SolveTheorem2(PlantParams{}, bad, 2.0, 1.0));

  SynthesisResult r;
  EXPECT_NO_THROW(r = SolveTheorem2(PlantParams{}, NominalEps1(), 0.5, 1.0));
  EXPECT_EQ(r.status, SynthesisStatus::kInfeasible) << r.message;
  EXPECT_FALSE(r.feasible());
  EXPECT_LT(r.MinMargin(), 0.0);
}

TEST(Theorem2, OnePercentBelowGammaMinIsInfeasible) {
  const SynthesisResult& best = NominalGammaMin();
  ASSERT_EQ(best.status, SynthesisStatus::kFeasible) << best.message;
  const SynthesisResult at = SolveTheorem2(PlantParams{}, NominalEps1(), best.gamma, 1.0);
  EXPECT_EQ(at.status, SynthesisStatus::kFeasible) << at.message;
  const SynthesisResult below = SolveTheorem2(PlantParams{}, NominalEps1(), 0.99 * best.gamma, 1.0);
  EXPECT_EQ(below.status, SynthesisStatus::kInfeasible) << below.message;
}

}  // namespace
}  // namespace activeseat
