#include "synthesis/ipm_solver.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "synthesis/sdp_verdict.hpp"

namespace activeseat {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string Ms(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", 1e3 * seconds);
  return buf;
}

// Fractions of SdpOptions::feasibility_tolerance by which Reduce() tightens every block, tried in
// turn until the kernel's y is strictly feasible.
constexpr double kTighteningFractions[] = {0.01, 0.1};

// The kernel's problem for an SdpProblem: active blocks (with variables) and used variables.
struct Reduced {
  IpmProblem kernel;
  std::vector<int> block_of;        // kernel block → problem block
  std::vector<double> block_scale;  // kernel block = problem block / block_scale
  std::vector<int> var_of;          // kernel variable → problem variable
  double c_scale = 1.0;             // kernel c = c(var_of) / c_scale
};

// Builds the kernel's problem. Every block is tightened to F_b(y) ⪰ shift·D_b, where D_b is the
// identity on the rows that carry data (relative to the kernel's block scale, where the largest
// entry is 1): the kernel's iterates satisfy their LMIs only up to a residual of the order of the
// gap tolerance, and the tightening turns that into a strictly feasible y, as DSDP's dual-scaling
// iterates are (see SdpOptions::feasibility_tolerance).
Reduced Reduce(const SdpProblem& problem, double shift) {
  Reduced red;
  const int m = problem.num_variables();
  std::vector<int> reduced(static_cast<std::size_t>(m), -1);
  for (int b = 0; b < problem.num_blocks(); ++b)
    for (int i = 0; i < m; ++i)
      if (!problem.coefficient_entries(b, i).empty()) reduced[static_cast<std::size_t>(i)] = 0;
  for (int i = 0; i < m; ++i)
    if (reduced[static_cast<std::size_t>(i)] == 0) {
      reduced[static_cast<std::size_t>(i)] = static_cast<int>(red.var_of.size());
      red.var_of.push_back(i);
    }
  const int mr = static_cast<int>(red.var_of.size());
  VectorXd c(mr);
  for (int k = 0; k < mr; ++k) c(k) = problem.objective()(red.var_of[static_cast<std::size_t>(k)]);
  red.c_scale = PowerOfTwoBelow(mr > 0 ? c.cwiseAbs().maxCoeff() : 0.0);
  red.kernel.c = c / red.c_scale;
  constexpr double kHugeEntry = 1e30;
  for (int b = 0; b < problem.num_blocks(); ++b) {
    if (!problem.BlockHasVariables(b)) continue;  // constant block: checked by eigenvalues only
    IpmBlock blk;
    blk.n = problem.block_size(b);
    std::vector<std::vector<SdpEntry>> coefficients;
    double a_max = 0.0, c0_max = 0.0;
    for (int i = 0; i < m; ++i) {
      const std::vector<SdpEntry>& e = problem.coefficient_entries(b, i);
      if (e.empty()) continue;
      blk.vars.push_back(reduced[static_cast<std::size_t>(i)]);
      coefficients.push_back(e);
      for (const SdpEntry& x : e) a_max = std::max(a_max, std::abs(x.value));
    }
    for (const SdpEntry& x : problem.constant_entries(b))
      c0_max = std::max(c0_max, std::abs(x.value));
    double scale = PowerOfTwoBelow(a_max);
    if (c0_max / scale > kHugeEntry) scale = PowerOfTwoBelow(c0_max);
    for (auto& list : coefficients)
      for (SdpEntry& x : list) x.value /= scale;
    blk.f0 = problem.BlockValue(b, VectorXd::Zero(m)) / scale;
    const double rel_shift = shift * problem.BlockScale(b) / scale;
    std::vector<char> has_data(static_cast<std::size_t>(blk.n), 0);
    for (int k = 0; k <= m; ++k)
      for (const SdpEntry& x :
           k == 0 ? problem.constant_entries(b) : problem.coefficient_entries(b, k - 1))
        if (x.value != 0.0)
          has_data[static_cast<std::size_t>(x.row)] = has_data[static_cast<std::size_t>(x.col)] = 1;
    for (int r = 0; r < blk.n; ++r)
      if (has_data[static_cast<std::size_t>(r)]) blk.f0(r, r) -= rel_shift;
    FactorBlock(blk, coefficients);
    red.kernel.blocks.push_back(std::move(blk));
    red.block_of.push_back(b);
    red.block_scale.push_back(scale);
  }
  return red;
}

// Problem-space y from the kernel's y (unused variables at 0 or at the bound).
VectorXd ExpandY(const SdpProblem& problem, const Reduced& red, const VectorXd& yk,
                 double y_bound) {
  const int m = problem.num_variables();
  VectorXd y = VectorXd::Zero(m);
  std::vector<char> used(static_cast<std::size_t>(m), 0);
  for (std::size_t k = 0; k < red.var_of.size(); ++k) {
    used[static_cast<std::size_t>(red.var_of[k])] = 1;
    if (yk.size() == static_cast<Eigen::Index>(red.var_of.size()))
      y(red.var_of[k]) = yk(static_cast<Eigen::Index>(k));
  }
  for (int i = 0; i < m; ++i) {
    const double ci = problem.objective()(i);
    if (!used[static_cast<std::size_t>(i)] && ci != 0.0) y(i) = ci > 0.0 ? -y_bound : y_bound;
  }
  return y;
}

// ⟨F, X⟩ for F given by its lower-triangle entries.
double Inner(const std::vector<SdpEntry>& f, const MatrixXd& x) {
  double sum = 0.0;
  for (const SdpEntry& e : f) sum += (e.row == e.col ? 1.0 : 2.0) * e.value * x(e.row, e.col);
  return sum;
}

// Farkas check on the original data: with Z (per kernel block, in the kernel's block scaling)
// projected onto the PSD cone and scaled to Σ⟨F0, Z⟩ = −1, ε_i = Σ⟨F_i, Z⟩, every y with
// ⟨F(y), Z⟩ ≥ 0 has max|y_i| ≥ 1/Σ|ε_i|. Returns that radius (0 if Z proves nothing).
double InfeasibilityRadius(const SdpProblem& problem, const Reduced& red,
                           const std::vector<MatrixXd>& z) {
  if (z.size() != red.block_of.size() || z.empty()) return 0.0;
  const int m = problem.num_variables();
  double f0z = 0.0;
  VectorXd az = VectorXd::Zero(m);
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (!z[k].allFinite()) return 0.0;
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (z[k] + z[k].transpose()));
    if (es.info() != Eigen::Success) return 0.0;
    const MatrixXd zp = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() *
                        es.eigenvectors().transpose() / red.block_scale[k];
    const int b = red.block_of[k];
    f0z += Inner(problem.constant_entries(b), zp);
    for (int i = 0; i < m; ++i) az(i) += Inner(problem.coefficient_entries(b, i), zp);
  }
  if (!(f0z < 0.0) || !std::isfinite(f0z)) return 0.0;
  const double sum = (az / -f0z).lpNorm<1>();
  if (!std::isfinite(sum)) return 0.0;
  return sum > 0.0 ? 1.0 / sum : std::numeric_limits<double>::infinity();
}

void AddProfile(IpmProfile& total, const IpmProfile& p) {
  total.scaling_s += p.scaling_s;
  total.schur_s += p.schur_s;
  total.factor_s += p.factor_s;
  total.solve_s += p.solve_s;
  total.step_s += p.step_s;
  total.total_s += p.total_s;
}

}  // namespace

SdpSolution IpmSolver::Solve(const SdpProblem& problem, const SdpOptions& options) const {
  return SolveProfiled(problem, options, nullptr);
}

SdpSolution IpmSolver::SolveProfiled(const SdpProblem& problem, const SdpOptions& options,
                                     IpmProfile* profile) const {
  const auto t0 = std::chrono::steady_clock::now();
  problem.Validate();
  Validate(options);
  SdpSolution s;
  s.solver = name();
  IpmProfile prof;
  IpmSettings settings;
  settings.gap_tolerance = options.gap_tolerance;
  settings.residual_tolerance = options.gap_tolerance;
  settings.y_bound = options.y_bound;
  settings.max_iterations = options.max_iterations;
  // First with a small tightening; if the kernel's y is not strictly feasible (an optimum on the
  // boundary, reached with a residual larger than the tightening), once more with a larger one.
  // The retry is kept only if it is strictly feasible or the first run did not converge.
  Reduced red, first_red;
  IpmResult run, first_run;
  int iterations = 0, runs = 0;
  for (double fraction : kTighteningFractions) {
    red = Reduce(problem, fraction * options.feasibility_tolerance);
    if (red.var_of.empty()) break;
    run = RunIpm(red.kernel, settings);
    AddProfile(prof, run.profile);
    iterations += run.iterations;
    ++runs;
    if (run.stop == IpmStop::kPrimalInfeasible || run.stop == IpmStop::kDualInfeasible) break;
    const VectorXd y = ExpandY(problem, red, run.y, options.y_bound);
    if (!y.allFinite()) break;
    if (problem.BlockMinEigenvalues(y).minCoeff() >= 0.0) break;
    if (runs == 1) {
      first_red = red;
      first_run = run;
    } else if (first_run.stop == IpmStop::kConverged) {
      red = std::move(first_red);
      run = std::move(first_run);
    }
  }
  const bool any = !red.var_of.empty();
  VectorXd yk = run.y;
  std::string ray_note;
  if (any && run.stop == IpmStop::kDualInfeasible) {
    // A ray d (cᵀd < 0, 𝒜(d) ⪰ 0): walk from a feasible point of the feasibility problem to the
    // y bound along it; the eigenvalue check below decides whether that point is feasible.
    IpmProblem feas = red.kernel;
    feas.c.setZero();
    const IpmResult f = RunIpm(feas, settings);
    AddProfile(prof, f.profile);
    const VectorXd d = run.y / std::max(run.y.cwiseAbs().maxCoeff(), 1e-300);
    if (f.stop == IpmStop::kConverged && d.allFinite()) {
      const double step = options.y_bound + f.y.cwiseAbs().maxCoeff();
      yk = f.y + step * d;
      ray_note = ", ray found, y = feasible point + ray at the bound";
    } else {
      ray_note = ", ray found but no feasible point (" + std::string(IpmStopName(f.stop)) + ")";
    }
  }
  s.y = ExpandY(problem, red, yk, options.y_bound);
  s.iterations = iterations;
  s.relative_gap = any ? run.relative_gap : 0.0;
  if (profile != nullptr) *profile = prof;

  if (!s.y.allFinite())
    return WithSdpStatus(
        std::move(s), SdpStatus::kNumericalTrouble,
        std::string("IPM returned no finite y (stop ") + IpmStopName(run.stop) + ")", t0);
  SdpRunOutcome outcome;
  outcome.backend = "IPM";
  outcome.ran = any;
  outcome.converged = run.stop == IpmStop::kConverged;
  outcome.iteration_limit = run.stop == IpmStop::kIterationLimit;
  outcome.says_infeasible =
      run.stop == IpmStop::kDualInfeasible || run.stop == IpmStop::kPrimalInfeasible;
  outcome.certificate_name = "the IPM's dual Z";
  if (any) {
    outcome.detail =
        std::string("IPM stop ") + IpmStopName(run.stop) +
        (run.detail.empty() ? "" : " (" + run.detail + ")") + ", " + std::to_string(iterations) +
        " iterations in " + std::to_string(runs) + " run(s), relative gap " +
        SdpSci(s.relative_gap) + ", residuals " + SdpSci(run.primal_residual) + " / " +
        SdpSci(run.dual_residual) + ", tau " + SdpSci(run.tau) + ", kappa " + SdpSci(run.kappa) +
        ray_note + "; kernel time [ms]: scaling " + Ms(prof.scaling_s) + ", schur " +
        Ms(prof.schur_s) + ", cholesky " + Ms(prof.factor_s) + ", directions " + Ms(prof.solve_s) +
        ", steps " + Ms(prof.step_s) + ", total " + Ms(prof.total_s) + "; ";
  } else {
    outcome.detail = "no block involves a variable, IPM not run; ";
  }
  return FinishSdpSolution(
      problem, options, outcome, [&] { return InfeasibilityRadius(problem, red, run.z); }, t0,
      std::move(s));
}

}  // namespace activeseat
