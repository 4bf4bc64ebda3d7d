// Tests of the Eigen interior-point backend (cpp/synthesis/ipm_solver.*, ipm_kernel.*): small
// SDPs with analytic optima, certificates of infeasibility and unboundedness, and the real
// Theorem 2 problems against the DSDP backend (an independent solver).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "controller_files/controller_file.hpp"
#include "plant/plant_params.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/dsdp_solver.hpp"
#include "synthesis/gamma_search.hpp"
#include "synthesis/ipm_solver.hpp"
#include "synthesis/sdp_backend.hpp"
#include "synthesis/theorem1.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A fixed rotation of ℝ³ (product of two Givens rotations).
MatrixXd Rotation3() {
  MatrixXd r1 = MatrixXd::Identity(3, 3), r2 = MatrixXd::Identity(3, 3);
  const double a = 0.7, b = -1.1;
  r1(0, 0) = r1(1, 1) = std::cos(a);
  r1(0, 1) = -std::sin(a);
  r1(1, 0) = std::sin(a);
  r2(1, 1) = r2(2, 2) = std::cos(b);
  r2(1, 2) = -std::sin(b);
  r2(2, 1) = std::sin(b);
  return r1 * r2;
}

TEST(IpmSolver, LargestEigenvalueByMinimisingTheShift) {
  // min t s.t. t·I − A ⪰ 0 has the optimum λ_max(A) = 5 for A = Q diag(1, −2, 5) Qᵀ.
  const MatrixXd q = Rotation3();
  const MatrixXd a = q * Eigen::Vector3d(1.0, -2.0, 5.0).asDiagonal() * q.transpose();
  SdpProblem p(1);
  const int b = p.AddBlock(3, "shift");
  p.AddConstant(b, -a);
  p.AddCoefficient(b, 0, MatrixXd::Identity(3, 3));
  p.SetObjectiveCoefficient(0, 1.0);
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_EQ(s.solver, "ipm");
  EXPECT_NEAR(s.y(0), 5.0, 1e-7) << s.message;
  EXPECT_TRUE(s.SatisfiesBlocks(1e-8));
  EXPECT_LE(s.relative_gap, 1e-8);
  EXPECT_GT(s.iterations, 0);
}

TEST(IpmSolver, SmallestEigenvalueByMaximisingTheShift) {
  // max t s.t. A − t·I ⪰ 0 (as min −t) has the optimum λ_min(A) = −2 for the same A.
  const MatrixXd q = Rotation3();
  const MatrixXd a = q * Eigen::Vector3d(1.0, -2.0, 5.0).asDiagonal() * q.transpose();
  SdpProblem p(1);
  const int b = p.AddBlock(3, "shift");
  p.AddConstant(b, a);
  p.AddCoefficient(b, 0, -MatrixXd::Identity(3, 3));
  p.SetObjectiveCoefficient(0, -1.0);
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_NEAR(s.y(0), -2.0, 1e-7) << s.message;
  EXPECT_TRUE(s.SatisfiesBlocks(0.0)) << s.message;  // strictly feasible (see Reduce())
}

TEST(IpmSolver, TwoByTwoLmiHasItsAnalyticOptimum) {
  // min y1 + 2·y2 s.t. [[y1, 1], [1, y2]] ⪰ 0 ⇔ y1, y2 ≥ 0, y1·y2 ≥ 1: y = (√2, 1/√2), 2√2.
  SdpProblem p(2);
  const int b = p.AddBlock(2, "hyperbola");
  p.AddConstantEntry(b, 1, 0, 1.0);
  p.AddCoefficientEntry(b, 0, 0, 0, 1.0);
  p.AddCoefficientEntry(b, 1, 1, 1, 1.0);
  p.SetObjective(Eigen::Vector2d(1.0, 2.0));
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  // The objective is quadratic in y near the curved boundary: y is accurate to √(gap).
  EXPECT_NEAR(s.y(0), std::sqrt(2.0), 1e-4) << s.message;
  EXPECT_NEAR(s.y(1), 1.0 / std::sqrt(2.0), 1e-4) << s.message;
  EXPECT_NEAR(s.objective, 2.0 * std::sqrt(2.0), 1e-7) << s.message;
  EXPECT_TRUE(s.SatisfiesBlocks(0.0)) << s.message;
  const SdpSolution d = DsdpSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(d.status, SdpStatus::kSolved) << d.message;
  EXPECT_NEAR(s.objective, d.objective, 1e-7);
}

TEST(IpmSolver, LovaszThetaOfTheFiveCycleIsSqrtFive) {
  // ϑ(C5) = min λ_max(J + Σ_e x_e E_e) over the edge entries: min t s.t. t·I − J − Σ x_e E_e ⪰ 0.
  constexpr int n = 5;
  SdpProblem p(1 + n);
  const int b = p.AddBlock(n, "theta");
  p.AddConstant(b, -MatrixXd::Ones(n, n));
  p.AddCoefficient(b, 0, MatrixXd::Identity(n, n));
  for (int e = 0; e < n; ++e) {
    MatrixXd edge = MatrixXd::Zero(n, n);
    edge(e, (e + 1) % n) = edge((e + 1) % n, e) = -1.0;
    p.AddCoefficient(b, 1 + e, edge);
  }
  p.SetObjectiveCoefficient(0, 1.0);
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_NEAR(s.objective, std::sqrt(5.0), 1e-7) << s.message;
  EXPECT_TRUE(s.SatisfiesBlocks(1e-8));
}

TEST(IpmSolver, ScalarLinearProgramReachesItsVertex) {
  // max y1 + y2 s.t. y1 + 2 y2 ≤ 4, 3 y1 + y2 ≤ 6, y ≥ 0: the vertex (8/5, 6/5), value 14/5.
  SdpProblem p(2);
  p.AddLinearInequality(Eigen::Vector2d(-1.0, -2.0), 4.0, "row1");
  p.AddLinearInequality(Eigen::Vector2d(-3.0, -1.0), 6.0, "row2");
  p.AddLinearInequality(Eigen::Vector2d(1.0, 0.0), 0.0, "y1>=0");
  p.AddLinearInequality(Eigen::Vector2d(0.0, 1.0), 0.0, "y2>=0");
  p.SetObjective(Eigen::Vector2d(-1.0, -1.0));
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_NEAR(s.y(0), 1.6, 1e-6);
  EXPECT_NEAR(s.y(1), 1.2, 1e-6);
  EXPECT_NEAR(s.objective, -2.8, 1e-7);
}

TEST(IpmSolver, InfeasibleLmiHasAVerifiedCertificate) {
  // [[y, 1], [1, −y]] ⪰ 0 would need −y² − 1 ≥ 0: infeasible for every y; and y ≥ 1 with it.
  SdpProblem p(1);
  const int b = p.AddBlock(2, "saddle");
  MatrixXd f0 = MatrixXd::Zero(2, 2), f1 = MatrixXd::Zero(2, 2);
  f0(0, 1) = f0(1, 0) = 1.0;
  f1(0, 0) = 1.0;
  f1(1, 1) = -1.0;
  p.AddConstant(b, f0);
  p.AddCoefficient(b, 0, f1);
  p.AddLinearInequality(VectorXd::Constant(1, 1.0), -1.0, "y>=1");
  p.SetObjectiveCoefficient(0, 1.0);
  SdpOptions o;
  const SdpSolution s = IpmSolver().Solve(p, o);
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.message;
  EXPECT_GE(s.infeasibility_radius, o.y_bound) << s.message;
  EXPECT_FALSE(s.SatisfiesBlocks(1e-6));
  // DSDP, an independent solver, also proves it infeasible.
  EXPECT_EQ(DsdpSolver().Solve(p, o).status, SdpStatus::kInfeasible);
}

TEST(IpmSolver, InfeasibleLinearInequalities) {
  // y ≥ 1 and y ≤ 0.
  SdpProblem p(1);
  p.AddLinearInequality(VectorXd::Constant(1, 1.0), -1.0, "y>=1");
  p.AddLinearInequality(VectorXd::Constant(1, -1.0), 0.0, "y<=0");
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.message;
  EXPECT_GE(s.infeasibility_radius, SdpOptions{}.y_bound);
}

TEST(IpmSolver, UnboundedObjectiveReachesTheBoundAtAFeasiblePoint) {
  // min −y1 s.t. [[1 + y1, y2], [y2, 1]] ⪰ 0: y1 → ∞ stays feasible.
  SdpProblem p(2);
  const int b = p.AddBlock(2, "cone");
  MatrixXd f1 = MatrixXd::Zero(2, 2), f2 = MatrixXd::Zero(2, 2);
  f1(0, 0) = 1.0;
  f2(0, 1) = f2(1, 0) = 1.0;
  p.AddConstant(b, MatrixXd::Identity(2, 2));
  p.AddCoefficient(b, 0, f1);
  p.AddCoefficient(b, 1, f2);
  p.SetObjective(Eigen::Vector2d(-1.0, 0.0));
  SdpOptions o;
  const SdpSolution s = IpmSolver().Solve(p, o);
  EXPECT_EQ(s.status, SdpStatus::kUnbounded) << s.message;
  EXPECT_GE(s.y.cwiseAbs().maxCoeff(), 0.999 * o.y_bound);
  EXPECT_TRUE(s.SatisfiesBlocks(1e-8 * o.y_bound)) << s.message;
}

TEST(IpmSolver, ConstantBlockAndUnusedVariableFollowTheDsdpContract) {
  // A violated constant block is infeasible whatever y; a variable in no block with zero cost
  // stays at 0.
  SdpProblem p(2);
  const int b = p.AddBlock(1, "constant");
  p.AddConstantEntry(b, 0, 0, -1.0);
  p.AddLinearInequality(Eigen::Vector2d(1.0, 0.0), 0.0, "y1>=0");
  const SdpSolution s = IpmSolver().Solve(p, SdpOptions{});
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.message;
  EXPECT_EQ(s.y(1), 0.0);
}

// A random block-diagonal SDP that is strictly feasible at y = 0 and bounded (a trace bound
// keeps y in a ball): min cᵀy s.t. I + Σ y_i A_i^b ⪰ 0 (three blocks), 1 − Σ y_i² ≥ 0 as an
// arrow block [[1, yᵀ], [y, I]] ⪰ 0.
SdpProblem RandomProblem(int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  SdpProblem p(m);
  for (int size : {6, 4, 1}) {
    const int b = p.AddBlock(size);
    p.AddConstant(b, MatrixXd::Identity(size, size));
    for (int i = 0; i < m; ++i) {
      MatrixXd a(size, size);
      for (int r = 0; r < size; ++r)
        for (int c = 0; c <= r; ++c) a(r, c) = a(c, r) = normal(rng);
      p.AddCoefficient(b, i, a);
    }
  }
  const int arrow = p.AddBlock(m + 1, "ball");
  p.AddConstant(arrow, MatrixXd::Identity(m + 1, m + 1));
  for (int i = 0; i < m; ++i) p.AddCoefficientEntry(arrow, i, i + 1, 0, 1.0);
  VectorXd c(m);
  for (int i = 0; i < m; ++i) c(i) = normal(rng);
  p.SetObjective(c);
  return p;
}

TEST(IpmSolver, RandomBlockSdpsAgreeWithDsdp) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const SdpProblem p = RandomProblem(8, seed);
    const SdpSolution ipm = IpmSolver().Solve(p, SdpOptions{});
    const SdpSolution dsdp = DsdpSolver().Solve(p, SdpOptions{});
    ASSERT_EQ(ipm.status, SdpStatus::kSolved) << "seed " << seed << ": " << ipm.message;
    ASSERT_EQ(dsdp.status, SdpStatus::kSolved) << "seed " << seed << ": " << dsdp.message;
    EXPECT_NEAR(ipm.objective, dsdp.objective, 1e-6 * (1.0 + std::abs(dsdp.objective)))
        << "seed " << seed;
  }
}

TEST(IpmSolver, BackendIsChosenByTheOptionsAndDsdpStaysTheDefault) {
  EXPECT_EQ(SdpOptions{}.backend, SdpBackend::kDsdp);
  EXPECT_EQ(SolverFor(SdpBackend::kDsdp).name(), "dsdp");
  EXPECT_EQ(SolverFor(SdpBackend::kIpm).name(), "ipm");
  EXPECT_STREQ(SdpBackendName(SdpBackend::kIpm), "ipm");
}

// ---- The Theorem 2 problems, IPM against DSDP -------------------------------------------------

SdpOptions WithBackend(SdpBackend backend) {
  SdpOptions o;
  o.backend = backend;
  return o;
}

// γ_min(ε = 1) with one backend: the bound problem (γ² free, without (33)) brackets the search,
// then the geometric bisection of SolveTheorem2's verified feasibility to relative width 1e-5.
double GammaMin(const DesignSpec& spec, SdpBackend backend, int* solves) {
  const PlantParams plant;
  const SdpOptions o = WithBackend(backend);
  const SynthesisResult bound = Theorem2GammaBound(plant, spec, 1.0, o);
  EXPECT_EQ(bound.status, SynthesisStatus::kFeasible) << bound.message;
  const double lb = bound.gamma_lower_bound;
  EXPECT_GT(lb, 0.0) << bound.message;
  std::vector<double> grid = {std::max(bound.gamma, lb) * (1.0 + 5e-6)};
  for (double g : {1.25, 1.6, 2.0, 3.0, 5.0, 10.0})
    if (g > grid.front()) grid.push_back(g);
  const GammaSearch s = SmallestFeasibleGamma(
      [&](double g) { return SolveTheorem2(plant, spec, g, 1.0, o).feasible(); }, grid, 1e-5, lb);
  EXPECT_TRUE(s.found);
  *solves = s.evaluations + 1;
  return s.gamma;
}

void ExpectBackendsAgree(const DesignSpec& spec, int vertices) {
  const PlantParams plant;
  ASSERT_EQ(static_cast<int>(EnumerateVertices(spec).size()), vertices);
  // The γ bound is one SDP optimum: both backends must agree on it.
  const SynthesisResult bd = Theorem2GammaBound(plant, spec, 1.0, WithBackend(SdpBackend::kDsdp));
  const SynthesisResult bi = Theorem2GammaBound(plant, spec, 1.0, WithBackend(SdpBackend::kIpm));
  ASSERT_TRUE(bd.feasible()) << bd.message;
  ASSERT_TRUE(bi.feasible()) << bi.message;
  EXPECT_NEAR(bi.gamma, bd.gamma, 1e-4 * bd.gamma) << bi.message << "\n" << bd.message;
  // The margin problem at γ = 2: the optimal t = max_i λ_max(Φ̄_i) (recomputed by the caller).
  const SynthesisResult md = SolveTheorem2(plant, spec, 2.0, 1.0, WithBackend(SdpBackend::kDsdp));
  const SynthesisResult mi = SolveTheorem2(plant, spec, 2.0, 1.0, WithBackend(SdpBackend::kIpm));
  ASSERT_TRUE(md.feasible()) << md.message;
  ASSERT_TRUE(mi.feasible()) << mi.message;
  auto worst_phi = [](const SynthesisResult& r) {
    double w = INFINITY;
    for (const SynthesisMargin& m : r.margins)
      if (m.name.rfind("phi", 0) == 0) w = std::min(w, m.margin);
    return w;
  };
  EXPECT_NEAR(worst_phi(mi), worst_phi(md), 1e-4 * std::abs(worst_phi(md)));
  // γ_min: the same search on each backend.
  int solves_d = 0, solves_i = 0;
  const double gd = GammaMin(spec, SdpBackend::kDsdp, &solves_d);
  const double gi = GammaMin(spec, SdpBackend::kIpm, &solves_i);
  EXPECT_NEAR(gi, gd, 1e-4 * gd);
  std::printf(
      "%d vertices: gamma bound dsdp %.7f ipm %.7f; gamma_min dsdp %.7f (%d solves) "
      "ipm %.7f (%d solves); margin-problem iterations dsdp %d ipm %d\n",
      vertices, bd.gamma, bi.gamma, gd, solves_d, gi, solves_i, md.iterations, mi.iterations);
}

TEST(IpmSolver, Theorem2NominalTwoVerticesMatchesDsdp) {
  const DesignSpec spec = NominalDesignSpec(PlantParams{});
  ExpectBackendsAgree(spec, 2);
}

TEST(IpmSolver, Theorem2Box32VerticesMatchesDsdp) {
  const DesignSpec spec = DesignSpecFromPlant(PlantParams{});
  ExpectBackendsAgree(spec, 32);
}

// ---- Theorem 1 certification of the shipped gain, IPM against DSDP ---------------------------

// The smallest γ that CheckTheorem1 certifies for `k` on `spec` with one backend (scan, then
// geometric bisection to relative width 1e-6).
double SmallestCertifiedGamma(const DesignSpec& spec, const Eigen::RowVector4d& k,
                              SdpBackend backend) {
  const SdpOptions o = WithBackend(backend);
  const GammaSearch s = SmallestFeasibleGamma(
      [&](double g) { return CheckTheorem1(spec, k, g, true, o).certified(); },
      {1.05, 1.1, 1.2, 1.3, 1.5, 2.0, 3.0}, 1e-6, 1.0);
  EXPECT_TRUE(s.found);
  return s.gamma;
}

TEST(IpmSolver, Theorem1CertifiesTheShippedGainAtLeastAsFarAsDsdp) {
  const std::string data = ACTIVESEAT_DATA_DIR;
  const ControllerFile file = LoadControllerFile(data + "/controllers/default.toml");
  const PlantParams plant = LoadPlantParams(data + "/params/paper_nominal.toml");
  const DesignSpec spec = RhoRobustBox(file.design_spec, plant);  // level 1, as shipped
  const Eigen::RowVector4d k(file.controller.K.data());
  ASSERT_EQ(file.certificate.level1.status, "feasible");
  // The margin problem at the shipped γ·1.01: the optimal t is an SDP optimum.
  const double gamma = 1.01 * file.certificate.level1.gamma;
  const CertificationResult cd =
      CheckTheorem1(spec, k, gamma, true, WithBackend(SdpBackend::kDsdp));
  const CertificationResult ci = CheckTheorem1(spec, k, gamma, true, WithBackend(SdpBackend::kIpm));
  ASSERT_TRUE(cd.certified()) << cd.message;
  ASSERT_TRUE(ci.certified()) << ci.message;
  // The smallest certified γ. Both certificates are verified by the same recomputed margins, so
  // the IPM must certify at least what DSDP certifies. It certifies more: below γ ≈ 1.2858 DSDP
  // stops on an indefinite Schur matrix with a gap of 1e-4..1e-2 (and even fails at 1.2859 after
  // certifying 1.2857), while the IPM converges; its γ is checked against cvxpy/CLARABEL in
  // tests/python/test_synthesis.py.
  const double gd = SmallestCertifiedGamma(spec, k, SdpBackend::kDsdp);
  const double gi = SmallestCertifiedGamma(spec, k, SdpBackend::kIpm);
  EXPECT_LE(gi, gd * (1.0 + 1e-4));
  EXPECT_TRUE(CheckTheorem1(spec, k, gd, true, WithBackend(SdpBackend::kIpm)).certified());
  EXPECT_LE(gi, file.certificate.level1.gamma);
  EXPECT_GT(gi, 0.99 * file.certificate.level1.gamma);
  std::printf(
      "Theorem 1, shipped gain, level 1 (%d vertices): smallest certified gamma dsdp "
      "%.7f ipm %.7f (file %.5f); margin-problem iterations dsdp %d ipm %d\n",
      ci.vertex_count, gd, gi, file.certificate.level1.gamma, cd.iterations, ci.iterations);
}

}  // namespace
}  // namespace activeseat
