// Tests of cpp/synthesis (SdpProblem, DsdpSolver, LmiBuilder) against independent references:
// eigenvalues fixed by construction, closed-form optima, Lyapunov equations solved by a Kronecker
// linear system, and H∞ norms from dense frequency sweeps. Nothing here trusts the solver status
// alone: every feasible answer is re-verified with Eigen.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "synthesis/dsdp_solver.hpp"
#include "synthesis/lmi_builder.hpp"
#include "synthesis/sdp_problem.hpp"
#include "synthesis/sdp_solver.hpp"

namespace activeseat {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

MatrixXd Eye(int n) { return MatrixXd::Identity(n, n); }

MatrixXd Mat(int rows, int cols, std::initializer_list<double> values) {
  MatrixXd m(rows, cols);
  auto it = values.begin();
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = *it++;
  return m;
}

double MaxEig(const MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (m + m.transpose()))
      .eigenvalues()
      .maxCoeff();
}
double MinEig(const MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (m + m.transpose()))
      .eigenvalues()
      .minCoeff();
}

// Expects `f` to throw ConfigError whose field contains `field_part`.
template <class F>
void ExpectConfigError(F f, const std::string& field_part) {
  try {
    f();
    ADD_FAILURE() << "expected ConfigError naming " << field_part;
  } catch (const ConfigError& e) {
    EXPECT_NE(e.field().find(field_part), std::string::npos)
        << "field '" << e.field() << "' does not name '" << field_part << "': " << e.what();
  }
}

// ---- references ---------------------------------------------------------------------------------

// Largest singular value of G(jω) = C (jωI − A)⁻¹ B + D.
double Gain(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D, double w) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXcd jwI = Eigen::MatrixXcd::Identity(n, n) * std::complex<double>(0.0, w);
  Eigen::MatrixXcd G = C.cast<std::complex<double>>() * (jwI - A.cast<std::complex<double>>())
                                                            .partialPivLu()
                                                            .solve(B.cast<std::complex<double>>()) +
                       D.cast<std::complex<double>>();
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
}

// H∞ norm by a dense logarithmic sweep over [w_lo, w_hi] (plus ω = 0 and the D term at ∞), refined
// by golden-section search around the best grid point.
double HinfBySweep(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D,
                   double w_lo = 1e-3, double w_hi = 1e3, int points = 200001) {
  double best = Gain(A, B, C, D, 0.0);
  double best_w = 0.0;
  const double ratio = std::log(w_hi / w_lo) / (points - 1);
  int best_i = -1;
  for (int i = 0; i < points; ++i) {
    const double w = w_lo * std::exp(ratio * i);
    const double g = Gain(A, B, C, D, w);
    if (g > best) best = g, best_w = w, best_i = i;
  }
  if (best_i > 0 && best_i < points - 1) {
    double a = w_lo * std::exp(ratio * (best_i - 1)), b = w_lo * std::exp(ratio * (best_i + 1));
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int k = 0; k < 200 && b - a > 1e-14 * best_w; ++k) {
      const double c = b - phi * (b - a), d = a + phi * (b - a);
      if (Gain(A, B, C, D, c) > Gain(A, B, C, D, d)) {
        b = d;
      } else {
        a = c;
      }
    }
    best = std::max(best, Gain(A, B, C, D, 0.5 * (a + b)));
  }
  if (D.size() > 0) best = std::max(best, Eigen::JacobiSVD<MatrixXd>(D).singularValues()(0));
  return best;
}

// Solution of AᵀP + PA + Q = 0 by the Kronecker-form linear system (column-major vec).
MatrixXd LyapunovByKronecker(const MatrixXd& A, const MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  MatrixXd K = MatrixXd::Zero(n * n, n * n);
  // vec(AᵀP) = (I ⊗ Aᵀ) vec(P), vec(PA) = (Aᵀ ⊗ I) vec(P).
  for (int b = 0; b < n; ++b) K.block(b * n, b * n, n, n) += A.transpose();
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) K.block(r * n, c * n, n, n) += A(c, r) * Eye(n);
  VectorXd q = Eigen::Map<const VectorXd>(Q.data(), n * n);
  VectorXd p = K.fullPivLu().solve(-q);
  return Eigen::Map<MatrixXd>(p.data(), n, n);
}

// Minimises γ² subject to the bounded-real lemma LMI (γ² a decision scalar); returns the solution.
struct BrlResult {
  LmiSolution solution;
  LmiVar P;
  double gamma = kNan;
};
BrlResult SolveBrl(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D,
                   double p_scale = 1.0) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()),
            p = static_cast<int>(C.rows());
  LmiBuilder lmi;
  LmiVar P = lmi.Symmetric(n, "P");
  LmiVar g2 = lmi.Scalar("gamma2");
  if (p_scale != 1.0) lmi.SetScale(P, p_scale);
  lmi.AddLmi(P, LmiRelation::kPositiveDefinite, "P");
  lmi.AddLmi(SymmetricBlockMatrix(
                 {{A.transpose() * P + P * A}, {B.transpose() * P, -g2 * Eye(m)}, {C, D, -Eye(p)}}),
             LmiRelation::kNegativeDefinite, "BRL");
  lmi.Minimize(g2);
  BrlResult r;
  r.P = P;
  r.solution = lmi.Solve(DsdpSolver());
  if (r.solution.status() == SdpStatus::kSolved) r.gamma = std::sqrt(r.solution.Value(g2)(0, 0));
  return r;
}

// ---- SdpProblem + DsdpSolver --------------------------------------------------------------------

TEST(SdpProblem, MaxEigenvalueOfMatrixWithKnownSpectrum) {
  // M = Q diag(λ) Qᵀ with an orthogonal Q from a QR factorisation: λ_max(M) = 3.25 exactly.
  const VectorXd lambda = (VectorXd(4) << -1.0, 0.5, 3.25, 2.0).finished();
  const MatrixXd Z = Mat(4, 4, {1, 2, 0, 1, 0, 1, 3, 1, 2, 0, 1, 1, 1, 1, 1, 4});
  const MatrixXd Q = Eigen::HouseholderQR<MatrixXd>(Z).householderQ();
  const MatrixXd M = Q * lambda.asDiagonal() * Q.transpose();
  SdpProblem p(1);  // minimise t s.t. t·I − M ⪰ 0
  const int b = p.AddBlock(4, "tI-M");
  p.AddConstant(b, -0.5 * (M + M.transpose()));
  p.AddCoefficient(b, 0, Eye(4));
  p.SetObjectiveCoefficient(0, 1.0);
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_NEAR(s.y(0), 3.25, 1e-6);
  EXPECT_NEAR(s.objective, 3.25, 1e-6);
  EXPECT_TRUE(s.SatisfiesBlocks(1e-9));
  EXPECT_GE(s.MinEigenvalue(), -1e-9);
  EXPECT_LT(s.MinEigenvalue(), 1e-5);  // at the optimum the block is singular
  EXPECT_GT(s.iterations, 0);
  EXPECT_GT(s.solve_time_s, 0.0);
  EXPECT_EQ(s.solver, "dsdp");
}

TEST(SdpProblem, LinearInequalitiesAndTripletEntries) {
  // minimise x0 + x1 s.t. [[x0, 1], [1, x1]] ⪰ 0, x0 ≥ 0.25 (triplets, one in the upper triangle):
  // optimum x0·x1 = 1 with x0 + x1 minimal → x0 = x1 = 1, objective 2.
  SdpProblem p(2);
  const int b = p.AddBlock(2);
  p.AddConstantEntry(b, 0, 1, 1.0);  // stored as (1, 0)
  p.AddCoefficientEntry(b, 0, 0, 0, 1.0);
  p.AddCoefficientEntry(b, 1, 1, 1, 0.5);
  p.AddCoefficientEntry(b, 1, 1, 1, 0.5);  // duplicates add up
  p.AddLinearInequality((VectorXd(2) << 1.0, 0.0).finished(), -0.25, "x0>=0.25");
  p.SetObjective(VectorXd::Ones(2));
  ASSERT_EQ(p.constant_entries(b).size(), 1u);
  EXPECT_EQ(p.constant_entries(b)[0].row, 1);
  EXPECT_EQ(p.constant_entries(b)[0].col, 0);
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_NEAR(s.y(0), 1.0, 1e-5);
  EXPECT_NEAR(s.y(1), 1.0, 1e-5);
  EXPECT_NEAR(s.objective, 2.0, 1e-6);
  ASSERT_EQ(s.block_min_eigenvalues.size(), 2);
  EXPECT_NEAR(s.block_min_eigenvalues(1), 0.75, 1e-5);  // x0 − 0.25 at x0 = 1
}

TEST(SdpProblem, InfeasibleIsAStatusNotAnException) {
  // [t, 0; 0, −t − 1] ⪰ 0 needs t ≥ 0 and t ≤ −1.
  SdpProblem p(1);
  const int b = p.AddBlock(2, "contradiction");
  p.AddConstantEntry(b, 1, 1, -1.0);
  p.AddCoefficientEntry(b, 0, 0, 0, 1.0);
  p.AddCoefficientEntry(b, 0, 1, 1, -1.0);
  SdpSolution s;
  ASSERT_NO_THROW(s = DsdpSolver().Solve(p, SdpOptions{}));
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.message;
  EXPECT_FALSE(s.SatisfiesBlocks(1e-6));
  EXPECT_LT(s.MinEigenvalue(), -0.4);  // the best compromise t = −1/2 violates by 1/2
  EXPECT_GE(s.infeasibility_radius, SdpOptions{}.y_bound);  // verified Farkas certificate
  EXPECT_NE(s.message.find("contradiction"), std::string::npos) << s.message;
}

TEST(SdpProblem, InfeasibleOnlyBeyondTheBoundIsReportedWithItsRadius) {
  // 1e12·(y − 1) ≥ 0 is feasible only for y ≥ 1e12, beyond the safeguard box |y| ≤ 1e7.
  SdpProblem p(1);
  p.AddLinearInequality(VectorXd::Constant(1, 1e12), -1e24);
  p.SetObjectiveCoefficient(0, 1.0);
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.message;
  EXPECT_NEAR(s.infeasibility_radius, 1e12, 1e6);
  SdpOptions wide;
  wide.y_bound = 1e15;
  const SdpSolution w = DsdpSolver().Solve(p, wide);
  ASSERT_EQ(w.status, SdpStatus::kSolved) << w.message;
  EXPECT_NEAR(w.y(0), 1e12, 1e4);
}

TEST(SdpProblem, ExtremeDataScalesAreEquilibratedExactly) {
  // s·(y − 3) ≥ 0 and s·[[2, 1], [1, 3]]·(y/3 − 1) + s·I ⪰ 0 with s from 1e-200 to 1e200: the
  // minimiser of y is 3 at every scale (DSDP alone fails at 1e-10 and never returns at 1e160).
  for (double scale : {1e-200, 1e-10, 1.0, 1e10, 1e200}) {
    SdpProblem p(1);
    p.AddLinearInequality(VectorXd::Constant(1, scale), -3.0 * scale);
    const int b = p.AddBlock(2);
    const MatrixXd M = Mat(2, 2, {2, 1, 1, 3});
    p.AddConstant(b, scale * (Eye(2) - M));
    p.AddCoefficient(b, 0, scale * M / 3.0);
    p.SetObjectiveCoefficient(0, 1.0);
    const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
    ASSERT_EQ(s.status, SdpStatus::kSolved) << "scale " << scale << ": " << s.message;
    EXPECT_NEAR(s.y(0), 3.0, 1e-6) << "scale " << scale;
  }
  // Extreme costs: argmin unchanged (DSDP alone prints errors at 1e30, ignores 1e-300).
  for (double cost : {1e-300, 1e30, 1e300}) {
    SdpProblem p(1);
    p.AddLinearInequality(VectorXd::Ones(1), -3.0);
    p.SetObjectiveCoefficient(0, cost);
    const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
    ASSERT_EQ(s.status, SdpStatus::kSolved) << "cost " << cost << ": " << s.message;
    EXPECT_NEAR(s.y(0), 3.0, 1e-6) << "cost " << cost;
  }
}

TEST(SdpProblem, UnboundedIsAStatus) {
  // minimise −t s.t. t ≥ 0.
  SdpProblem p(1);
  p.AddLinearInequality(VectorXd::Ones(1), 0.0);
  p.SetObjectiveCoefficient(0, -1.0);
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  EXPECT_EQ(s.status, SdpStatus::kUnbounded) << s.message;
  EXPECT_GT(s.y(0), 0.99 * SdpOptions{}.y_bound);
  EXPECT_TRUE(s.SatisfiesBlocks());
}

TEST(SdpProblem, VariableInNoBlockWithCostIsUnbounded) {
  SdpProblem p(2);
  p.AddLinearInequality((VectorXd(2) << 1.0, 0.0).finished(), 0.0);  // y0 ≥ 0
  p.SetObjective((VectorXd(2) << 1.0, 1.0).finished());              // y1 appears nowhere
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  EXPECT_EQ(s.status, SdpStatus::kUnbounded) << s.message;
  EXPECT_NEAR(s.y(0), 0.0, 1e-6);
  EXPECT_EQ(s.y(1), -SdpOptions{}.y_bound);
}

TEST(SdpProblem, VariableInNoBlockWithoutCostIsFixedAtZero) {
  SdpProblem p(2);
  p.AddLinearInequality((VectorXd(2) << 1.0, 0.0).finished(), -2.0);  // y0 ≥ 2
  p.SetObjectiveCoefficient(0, 1.0);
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.message;
  EXPECT_NEAR(s.y(0), 2.0, 1e-6);
  EXPECT_EQ(s.y(1), 0.0);
}

TEST(SdpProblem, ConstantBlockIsCheckedWithoutTheSolver) {
  SdpProblem p(1);
  p.AddLinearInequality(VectorXd::Ones(1), 0.0);
  const int b = p.AddBlock(2, "constant");
  p.AddConstant(b, Mat(2, 2, {1, 2, 2, 1}));  // eigenvalues −1, 3
  const SdpSolution s = DsdpSolver().Solve(p, SdpOptions{});
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.message;
  EXPECT_NEAR(s.block_min_eigenvalues(b), -1.0, 1e-12);
}

TEST(SdpProblem, IterationLimitIsAStatus) {
  SdpProblem p(1);
  const int b = p.AddBlock(3);
  p.AddConstant(b, -Mat(3, 3, {2, 1, 0, 1, 3, 1, 0, 1, 4}));
  p.AddCoefficient(b, 0, Eye(3));
  p.SetObjectiveCoefficient(0, 1.0);
  SdpOptions o;
  o.max_iterations = 1;
  const SdpSolution s = DsdpSolver().Solve(p, o);
  EXPECT_EQ(s.status, SdpStatus::kIterationLimit) << s.message;
  EXPECT_LE(s.iterations, 1);
}

TEST(SdpProblem, DsdpWritesNothingToStdout) {
  testing::internal::CaptureStdout();
  {
    SdpProblem infeasible(1);
    const int b = infeasible.AddBlock(2);
    infeasible.AddConstantEntry(b, 1, 1, -1.0);
    infeasible.AddCoefficientEntry(b, 0, 0, 0, 1.0);
    infeasible.AddCoefficientEntry(b, 0, 1, 1, -1.0);
    EXPECT_EQ(DsdpSolver().Solve(infeasible, SdpOptions{}).status, SdpStatus::kInfeasible);
    SdpProblem unbounded(1);
    unbounded.AddLinearInequality(VectorXd::Ones(1), 0.0);
    unbounded.SetObjectiveCoefficient(0, -1.0);
    EXPECT_EQ(DsdpSolver().Solve(unbounded, SdpOptions{}).status, SdpStatus::kUnbounded);
    EXPECT_TRUE(std::isfinite(
        SolveBrl(Mat(1, 1, {-2}), Mat(1, 1, {1}), Mat(1, 1, {1}), Mat(1, 1, {0})).gamma));
    SdpProblem huge_cost(1);  // unequilibrated, DSDP prints "DSDP Error in function ..."
    huge_cost.AddLinearInequality(VectorXd::Ones(1), -3.0);
    huge_cost.SetObjectiveCoefficient(0, 1e30);
    EXPECT_EQ(DsdpSolver().Solve(huge_cost, SdpOptions{}).status, SdpStatus::kSolved);
  }
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
}

TEST(SdpProblem, BadInputsNameTheField) {
  SdpProblem p(2);
  const int b = p.AddBlock(2, "blk");
  ExpectConfigError([&] { p.AddConstant(b, Mat(2, 2, {1, 2, 3, 4})); }, "sdp.block[0 'blk'].F0");
  ExpectConfigError([&] { p.AddCoefficient(b, 1, Eye(3)); }, "sdp.block[0 'blk'].F[1]");
  ExpectConfigError([&] { p.AddCoefficientEntry(b, 0, 1, 0, kNan); }, "F[0](1,0)");
  ExpectConfigError([&] { p.AddCoefficientEntry(b, 2, 0, 0, 1.0); }, "sdp.variable");
  ExpectConfigError([&] { p.AddConstantEntry(b, 2, 0, 1.0); }, "sdp.block[0 'blk'].F0(2,0)");
  ExpectConfigError([&] { p.AddConstantEntry(3, 0, 0, 1.0); }, "sdp.block");
  ExpectConfigError([&] { p.AddBlock(0); }, "sdp.block[1].size");
  ExpectConfigError([&] { p.SetObjective(VectorXd::Ones(3)); }, "sdp.objective");
  ExpectConfigError([&] { p.SetObjectiveCoefficient(1, kNan); }, "sdp.objective[1]");
  ExpectConfigError([&] { p.AddLinearInequality(VectorXd::Ones(1), 0.0); }, ".a");
  ExpectConfigError([] { SdpProblem q(0); }, "sdp.num_variables");
  ExpectConfigError([] { DsdpSolver().Solve(SdpProblem(1), SdpOptions{}); }, "sdp.blocks");
  try {
    p.AddConstant(b, Mat(2, 2, {1, 2, 3, 4}));
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not symmetric"), std::string::npos) << e.what();
  }
  SdpOptions o;
  o.gap_tolerance = 0.0;
  ExpectConfigError([&] { DsdpSolver().Solve(p, o); }, "sdp_options.gap_tolerance");
  o = SdpOptions{};
  o.y_bound = kNan;
  ExpectConfigError([&] { DsdpSolver().Solve(p, o); }, "sdp_options.y_bound");
  o = SdpOptions{};
  o.max_iterations = 0;
  ExpectConfigError([&] { DsdpSolver().Solve(p, o); }, "sdp_options.max_iterations");
}

TEST(SdpSolution, DefaultsToNotRun) {
  const SdpSolution s;
  EXPECT_EQ(s.status, SdpStatus::kNotRun);
  EXPECT_FALSE(s.SatisfiesBlocks());
  EXPECT_STREQ(SdpStatusName(s.status), "not_run");
  EXPECT_STREQ(SdpStatusName(SdpStatus::kNumericalTrouble), "numerical_trouble");
}

// ---- LmiBuilder: closed-form optima -------------------------------------------------------------

TEST(LmiBuilder, SchurComplementClosedForm) {
  // minimise t s.t. [[t, x], [x, 1]] ⪰ 0 and x ≥ 3  →  t = x² = 9 at x = 3.
  LmiBuilder lmi;
  LmiVar t = lmi.Scalar("t"), x = lmi.Scalar("x");
  lmi.AddLmi(SymmetricBlockMatrix({{t}, {x, LmiExpr::Scalar(1.0)}}),
             LmiRelation::kPositiveSemidefinite, "schur");
  lmi.AddLmi(x - LmiExpr::Scalar(3.0), LmiRelation::kPositiveSemidefinite, "x>=3");
  lmi.Minimize(t);
  const LmiSolution s = lmi.Solve(DsdpSolver());
  ASSERT_EQ(s.status(), SdpStatus::kSolved) << s.message();
  EXPECT_NEAR(s.Value(t)(0, 0), 9.0, 1e-5);
  EXPECT_NEAR(s.Value(x)(0, 0), 3.0, 1e-6);
  EXPECT_NEAR(s.objective(), 9.0, 1e-5);
  EXPECT_TRUE(s.AllHold(1e-8));
}

TEST(LmiBuilder, MaximumEigenvalueAsTraceOfScaledIdentity) {
  // maximise −t (i.e. minimise t) s.t. t·I − M ⪰ 0; M has eigenvalues 1, 2, 4 (tridiagonal
  // similarity of diag(1, 2, 4) by a rotation).
  const double c = std::cos(0.3), sn = std::sin(0.3);
  MatrixXd R = Eye(3);
  R.block(0, 0, 2, 2) << c, -sn, sn, c;
  const MatrixXd M =
      R * VectorXd((VectorXd(3) << 1.0, 2.0, 4.0).finished()).asDiagonal() * R.transpose();
  LmiBuilder lmi;
  LmiVar t = lmi.Scalar("t");
  lmi.AddLmi(t * Eye(3) - M, LmiRelation::kPositiveSemidefinite, "tI-M");
  lmi.Maximize(-1.0 * t);
  const LmiSolution s = lmi.Solve(DsdpSolver());
  ASSERT_EQ(s.status(), SdpStatus::kSolved) << s.message();
  EXPECT_NEAR(s.Value(t)(0, 0), 4.0, 1e-6);
  EXPECT_NEAR(s.objective(), -4.0, 1e-6);  // the stated (maximised) function
}

TEST(LmiBuilder, MinimumTraceGivesTheLyapunovSolution) {
  // minimise tr P s.t. AᵀP + PA + Q ⪯ 0: the minimiser is the solution of AᵀP + PA + Q = 0.
  const MatrixXd A = Mat(3, 3, {-1, 2, 0, 0, -2, 1, 1, 0, -3});
  const MatrixXd Q = Mat(3, 3, {2, 0.5, 0, 0.5, 1, 0, 0, 0, 1});
  const MatrixXd P_ref = LyapunovByKronecker(A, Q);
  ASSERT_LT((A.transpose() * P_ref + P_ref * A + Q).norm(), 1e-10);
  LmiBuilder lmi;
  LmiVar P = lmi.Symmetric(3, "P");
  lmi.AddLmi(A.transpose() * P + P * A + Q, LmiRelation::kNegativeSemidefinite, "lyap");
  lmi.Minimize(Trace(P));
  const LmiSolution s = lmi.Solve(DsdpSolver());
  ASSERT_EQ(s.status(), SdpStatus::kSolved) << s.message();
  EXPECT_LT((s.Value(P) - P_ref).norm() / P_ref.norm(), 1e-5);
  EXPECT_NEAR(s.objective(), P_ref.trace(), 1e-5 * P_ref.trace());
  // Value(expr) agrees with the expression evaluated by hand.
  const MatrixXd Pv = s.Value(P);
  EXPECT_LT((s.Value(A.transpose() * P + P * A) - (A.transpose() * Pv + Pv * A)).norm(), 1e-12);
}

// ---- LmiBuilder: Lyapunov feasibility -----------------------------------------------------------

// Feasibility: P ⪰ I (P ≻ 0 normalised, the LMIs are homogeneous in P) and AᵀP + PA ≺ 0.
LmiSolution LyapunovFeasibility(const MatrixXd& A, LmiVar* P_out) {
  const int n = static_cast<int>(A.rows());
  LmiBuilder lmi;
  LmiVar P = lmi.Symmetric(n, "P");
  lmi.AddLmi(P - Eye(n), LmiRelation::kPositiveSemidefinite, "P>=I");
  lmi.AddLmi(A.transpose() * P + P * A, LmiRelation::kNegativeDefinite, "lyap", 1e-6);
  *P_out = P;
  return lmi.Solve(DsdpSolver());
}

TEST(LmiBuilder, LyapunovFeasibleForHurwitzMatrices) {
  const std::vector<MatrixXd> hurwitz = {
      Mat(2, 2, {0, 1, -4, -0.2}),                        // lightly damped oscillator
      Mat(3, 3, {-0.5, 10, 0, 0, -0.5, 10, 0, 0, -0.5}),  // strongly non-normal
      Mat(1, 1, {-3})};
  for (const MatrixXd& A : hurwitz) {
    ASSERT_LT(Eigen::EigenSolver<MatrixXd>(A).eigenvalues().real().maxCoeff(), 0.0);
    LmiVar P;
    const LmiSolution s = LyapunovFeasibility(A, &P);
    ASSERT_EQ(s.status(), SdpStatus::kSolved) << s.message();
    const MatrixXd Pv = s.Value(P);
    EXPECT_GT(MinEig(Pv), 0.999);                         // P ⪰ I ≻ 0
    EXPECT_LT(MaxEig(A.transpose() * Pv + Pv * A), 0.0);  // strict, by eigenvalues
    EXPECT_TRUE(s.AllHold(1e-8));
    ASSERT_EQ(s.Margins().size(), 2u);
    EXPECT_EQ(s.Margins()[1].name, "lyap");
    EXPECT_EQ(s.Margins()[1].required, 1e-6);
    EXPECT_GE(s.Margins()[1].margin, 1e-6 - 1e-9);
    EXPECT_NEAR(s.Margins()[1].margin, -MaxEig(A.transpose() * Pv + Pv * A), 1e-9);
  }
}

TEST(LmiBuilder, LyapunovInfeasibleForUnstableMatrix) {
  const MatrixXd A = Mat(2, 2, {0.5, 1, 0, -1});  // eigenvalue +0.5
  LmiVar P;
  LmiSolution s;
  ASSERT_NO_THROW(s = LyapunovFeasibility(A, &P));
  EXPECT_EQ(s.status(), SdpStatus::kInfeasible) << s.message();
  EXPECT_FALSE(s.AllHold(1e-6));
  EXPECT_LT(s.MinMargin(), 0.0);
}

TEST(LmiBuilder, StateFeedbackWithFullVariable) {
  // Find X ≻ 0, Y with AX + XAᵀ + BY + YᵀBᵀ ≺ 0 for an unstable A; K = Y X⁻¹ must stabilise.
  const MatrixXd A = Mat(2, 2, {0, 1, 2, -1});  // eigenvalues 1, −2
  const MatrixXd B = Mat(2, 1, {0, 1});
  LmiBuilder lmi;
  LmiVar X = lmi.Symmetric(2, "X");
  LmiVar Y = lmi.Full(1, 2, "Y");
  lmi.AddLmi(X - Eye(2), LmiRelation::kPositiveSemidefinite, "X>=I");
  LmiExpr BY = B * Y;
  lmi.AddLmi(A * X + X * A.transpose() + BY + BY.Transpose(), LmiRelation::kNegativeDefinite,
             "closed-loop", 1e-4);
  const LmiSolution s = lmi.Solve(DsdpSolver());
  ASSERT_EQ(s.status(), SdpStatus::kSolved) << s.message();
  const MatrixXd K = s.Value(Y) * s.Value(X).inverse();
  EXPECT_LT(Eigen::EigenSolver<MatrixXd>(A + B * K).eigenvalues().real().maxCoeff(), 0.0);
  EXPECT_EQ(s.Value(Y).rows(), 1);
  EXPECT_EQ(s.Value(Y).cols(), 2);
}

// ---- LmiBuilder: bounded-real lemma
// --------------------------------------------------------------

TEST(LmiBuilder, BoundedRealLemmaFirstOrder) {
  for (double a : {0.5, 2.0, 10.0}) {  // G(s) = 1/(s + a), ‖G‖∞ = 1/a
    const BrlResult r = SolveBrl(Mat(1, 1, {-a}), Mat(1, 1, {1}), Mat(1, 1, {1}), Mat(1, 1, {0}));
    ASSERT_EQ(r.solution.status(), SdpStatus::kSolved) << r.solution.message();
    EXPECT_NEAR(r.gamma, 1.0 / a, 1e-4 / a) << "a = " << a;
    EXPECT_TRUE(r.solution.AllHold(1e-9));
  }
}

TEST(LmiBuilder, BoundedRealLemmaLightlyDampedSecondOrder) {
  // G(s) = ω²/(s² + 2ζωs + ω²), ζ = 0.05: resonant peak ≈ 10, found by a dense sweep.
  const double w0 = 2.0, zeta = 0.05;
  const MatrixXd A = Mat(2, 2, {0, 1, -w0 * w0, -2 * zeta * w0});
  const MatrixXd B = Mat(2, 1, {0, w0 * w0});
  const MatrixXd C = Mat(1, 2, {1, 0});
  const MatrixXd D = Mat(1, 1, {0});
  const double peak = HinfBySweep(A, B, C, D);
  ASSERT_NEAR(peak, 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta)), 1e-6);  // sanity of the sweep
  const BrlResult r = SolveBrl(A, B, C, D);
  ASSERT_EQ(r.solution.status(), SdpStatus::kSolved) << r.solution.message();
  EXPECT_NEAR(r.gamma, peak, 1e-4 * peak);
  EXPECT_TRUE(r.solution.AllHold(1e-9));
}

TEST(LmiBuilder, BoundedRealLemmaMimoWithFeedthrough) {
  const MatrixXd A = Mat(3, 3, {-1, 2, 0, -2, -1, 0.5, 0, 0, -0.3});
  const MatrixXd B = Mat(3, 2, {1, 0, 0, 1, 0.5, -1});
  const MatrixXd C = Mat(2, 3, {1, 0, 1, 0, 1, -0.5});
  const MatrixXd D = Mat(2, 2, {0.1, 0, 0.2, -0.1});
  const double peak = HinfBySweep(A, B, C, D);
  const BrlResult r = SolveBrl(A, B, C, D);
  ASSERT_EQ(r.solution.status(), SdpStatus::kSolved) << r.solution.message();
  EXPECT_NEAR(r.gamma, peak, 1e-4 * peak);
}

TEST(LmiBuilder, ScalingDoesNotChangeTheAnswer) {
  const MatrixXd A = Mat(2, 2, {0, 1, -4, -0.4});
  const MatrixXd B = Mat(2, 1, {0, 4});
  const MatrixXd C = Mat(1, 2, {1, 0});
  const MatrixXd D = Mat(1, 1, {0});
  const BrlResult plain = SolveBrl(A, B, C, D);
  const BrlResult scaled = SolveBrl(A, B, C, D, 10.0);
  ASSERT_EQ(plain.solution.status(), SdpStatus::kSolved) << plain.solution.message();
  ASSERT_EQ(scaled.solution.status(), SdpStatus::kSolved) << scaled.solution.message();
  EXPECT_NEAR(scaled.gamma, plain.gamma, 1e-5 * plain.gamma);
  // The solver sees P/10: its y is ten times smaller than the P entries.
  EXPECT_NEAR(scaled.solution.sdp.y(0) * 10.0, scaled.solution.Value(scaled.P)(0, 0), 1e-12);
  EXPECT_NEAR(plain.solution.sdp.y(0), plain.solution.Value(plain.P)(0, 0), 1e-12);
}

// ---- LmiBuilder: bad inputs ---------------------------------------------------------------------

TEST(LmiBuilder, BadInputsNameTheField) {
  LmiBuilder lmi;
  LmiVar P = lmi.Symmetric(2, "P");
  LmiVar g = lmi.Scalar("g");
  ExpectConfigError(
      [&] {
        lmi.AddLmi(P + Mat(2, 2, {0, 1, 0, 0}), LmiRelation::kNegativeDefinite, "asym");
      },
      "lmi['asym'].constant");
  ExpectConfigError([&] { (void)(P + Eye(3)); }, "LmiExpr operator+");
  ExpectConfigError(
      [&] {
        (void)(Mat(3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1}) * P);
      },
      "LmiExpr operator*");
  ExpectConfigError([&] { (void)LmiExpr(Mat(1, 1, {kNan})); }, "LmiExpr constant");
  ExpectConfigError([&] { (void)(kNan * P); }, "LmiExpr operator*");
  ExpectConfigError([&] { lmi.AddLmi(LmiExpr(), LmiRelation::kPositiveDefinite, "empty"); },
                    "lmi['empty']");
  ExpectConfigError(
      [&] {
        lmi.AddLmi(Mat(2, 3, {1, 0, 0, 0, 1, 0}) * LmiExpr(Eye(3)), LmiRelation::kPositiveDefinite,
                   "rect");
      },
      "lmi['rect']");
  ExpectConfigError([&] { lmi.Minimize(P); }, "lmi.objective");
  ExpectConfigError([&] { lmi.SetScale(P, -1.0); }, "lmi.scale['P']");
  ExpectConfigError([&] { lmi.SetDefaultStrictMargin(kNan); }, "lmi.default_strict_margin");
  ExpectConfigError([&] { lmi.AddLmi(P, LmiRelation::kPositiveDefinite, "neg", -1.0); },
                    "lmi['neg'].strict_margin");
  // A wrongly completed block matrix: (0,1) is not the transpose of (1,0).
  ExpectConfigError(
      [&] {
        lmi.AddLmi(SymmetricBlockMatrix({{P, Mat(2, 1, {1, 0}) * g}, {Mat(1, 2, {0, 1}) * g, g}}),
                   LmiRelation::kNegativeDefinite, "blocks");
      },
      "lmi['blocks'].g");
  ExpectConfigError(
      [&] {
        (void)SymmetricBlockMatrix({{P}, {LmiExpr(), LmiExpr()}});
      },
      "BlockMatrix");
  // Variables of another builder.
  LmiBuilder other;
  LmiVar Q = other.Symmetric(2, "Q");
  ExpectConfigError([&] { lmi.AddLmi(Q, LmiRelation::kPositiveDefinite, "foreign"); },
                    "lmi['foreign']");
  ExpectConfigError([&] { lmi.AddLmi(LmiVar(), LmiRelation::kPositiveDefinite); }, "LmiExpr");
  ExpectConfigError([] { LmiBuilder().BuildProblem(); }, "lmi.variables");
  ExpectConfigError([&] { other.BuildProblem(); }, "lmi.lmis");
}

}  // namespace
}  // namespace activeseat
