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

// The bound-then-verify search and the plain scan + bisection find the same γ_min to the
// tolerance, on the nominal spec and on the isolation spec (whose w_max = 0.01 constraints are
// looser), and the bound's lower end is below both (it ignores (33)).
TEST(Theorem2, BoundThenVerifyAgreesWithScanBisection) {
  DesignSpec iso = IsolationDesignSpec(PlantParams{});
  iso.epsilon_grid = {0.1, 1.0};
  for (const DesignSpec& spec : {NominalEps1(), iso}) {
    const SynthesisResult fast =
        MinimizeGamma(PlantParams{}, spec, 1e-3, GammaSearchMethod::kBoundThenVerify);
    const SynthesisResult slow =
        MinimizeGamma(PlantParams{}, spec, 1e-3, GammaSearchMethod::kScanBisection);
    ASSERT_TRUE(fast.feasible()) << fast.message;
    ASSERT_TRUE(slow.feasible()) << slow.message;
    EXPECT_NEAR(fast.gamma, slow.gamma, 1.5e-3 * slow.gamma) << fast.message << "\n"
                                                             << slow.message;
    EXPECT_LE(fast.solve_count, slow.solve_count);
    const SynthesisResult bound = Theorem2GammaBound(PlantParams{}, spec, fast.epsilon);
    ASSERT_TRUE(bound.feasible()) << bound.message;
    const double lb = bound.gamma_lower_bound;
    EXPECT_GT(lb, 0.0) << bound.message;
    EXPECT_LE(lb, slow.gamma * (1.0 + 1e-9));
    EXPECT_LE(lb, bound.gamma * (1.0 + 1e-9));
    std::printf("gamma_min %.5f (%d solves) vs %.5f (%d solves); bound [%.5f, %.5f]\n", fast.gamma,
                fast.solve_count, slow.gamma, slow.solve_count, lb, bound.gamma);
  }
}

// Below the bound's lower end no γ is feasible, even without the constraints: checked by the
// fixed-γ margin problem at 0.99·γ_lb.
TEST(Theorem2, BelowTheGammaBoundIsInfeasible) {
  const DesignSpec spec = NominalEps1();
  const SynthesisResult bound = Theorem2GammaBound(PlantParams{}, spec, 1.0);
  ASSERT_TRUE(bound.feasible()) << bound.message;
  const double lb = bound.gamma_lower_bound;
  ASSERT_GT(lb, 0.0);
  const SynthesisResult below = SolveTheorem2(PlantParams{}, spec, 0.99 * lb, 1.0);
  EXPECT_EQ(below.status, SynthesisStatus::kInfeasible) << below.message;
}

}  // namespace
}  // namespace activeseat
