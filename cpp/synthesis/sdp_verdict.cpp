#include "synthesis/sdp_verdict.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace activeseat {

std::string SdpSci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3e", v);
  return buf;
}

double PowerOfTwoBelow(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return 1.0;
  return std::ldexp(1.0, std::ilogb(v));
}

SdpSolution WithSdpStatus(SdpSolution s, SdpStatus status, std::string message,
                          std::chrono::steady_clock::time_point t0) {
  s.status = status;
  s.message = std::move(message);
  s.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

SdpSolution FinishSdpSolution(const SdpProblem& problem, const SdpOptions& options,
                              const SdpRunOutcome& run,
                              const std::function<double()>& infeasibility_radius,
                              std::chrono::steady_clock::time_point t0, SdpSolution s) {
  auto finish = [&](SdpStatus status, std::string message) {
    return WithSdpStatus(std::move(s), status, std::move(message), t0);
  };
  s.objective = problem.ObjectiveValue(s.y);
  s.block_min_eigenvalues = problem.BlockMinEigenvalues(s.y);
  s.block_scales.resize(problem.num_blocks());
  for (int b = 0; b < problem.num_blocks(); ++b) s.block_scales(b) = problem.BlockScale(b);
  // Feasibility relative to each block's data scale; "worst" is the block with the largest
  // relative violation.
  auto violation = [&](int b) {
    const double lam = s.block_min_eigenvalues(b);
    if (std::isnan(lam)) return std::numeric_limits<double>::infinity();
    return s.block_scales(b) > 0.0 ? -lam / s.block_scales(b) : -lam;
  };
  bool feasible = true, constant_block_violated = false;
  int worst = 0;
  for (int b = 0; b < problem.num_blocks(); ++b) {
    const bool ok = violation(b) <= options.feasibility_tolerance;
    feasible = feasible && ok;
    if (!ok && !problem.BlockHasVariables(b)) constant_block_violated = true;
    if (violation(b) > violation(worst)) worst = b;
  }
  const bool at_bound = s.y.cwiseAbs().maxCoeff() >= 0.999 * options.y_bound;

  std::string block_name = "block " + std::to_string(worst);
  if (!problem.block_name(worst).empty()) block_name += " '" + problem.block_name(worst) + "'";
  const std::string detail = run.detail + "min block eigenvalue " +
                             SdpSci(s.block_min_eigenvalues(worst)) + " (" + block_name + ")";

  if (feasible) {
    if (at_bound || run.says_unbounded)
      return finish(SdpStatus::kUnbounded,
                    "unbounded: y reached the safeguard bound |y_i| = " + SdpSci(options.y_bound) +
                        " (objective unbounded below, or y_bound too small); " + detail);
    if (!run.ran || run.converged) return finish(SdpStatus::kSolved, "solved: " + detail);
    if (run.iteration_limit)
      return finish(SdpStatus::kIterationLimit,
                    "iteration limit reached (y is feasible, maybe not optimal); " + detail);
    if (!run.says_infeasible && s.relative_gap <= options.accept_gap_tolerance)
      return finish(SdpStatus::kSolved, "solved (" + run.backend +
                                            " stopped early, y verified feasible, gap within "
                                            "accept_gap_tolerance): " +
                                            detail);
    return finish(SdpStatus::kNumericalTrouble,
                  "numerical trouble: y is feasible but the gap is not closed; " + detail);
  }
  if (constant_block_violated)
    return finish(SdpStatus::kInfeasible,
                  "infeasible: a block without variables is not positive semidefinite; " + detail);
  // Infeasibility is only reported with a verified certificate (a backend's flags alone are not
  // reliable on badly scaled data, and the y box can cause them).
  s.infeasibility_radius = infeasibility_radius();
  const std::string certificate = "; " + run.certificate_name +
                                  " excludes every y with max|y_i| < " +
                                  SdpSci(s.infeasibility_radius);
  if (s.infeasibility_radius >= options.y_bound)
    return finish(SdpStatus::kInfeasible, "infeasible: " + detail + certificate);
  if (at_bound)
    return finish(SdpStatus::kNumericalTrouble,
                  "numerical trouble: y is infeasible and reached the safeguard bound |y_i| = " +
                      SdpSci(options.y_bound) + " (increase y_bound or scale the problem); " +
                      detail + certificate);
  if (run.iteration_limit)
    return finish(SdpStatus::kIterationLimit,
                  "iteration limit reached (y infeasible); " + detail + certificate);
  return finish(SdpStatus::kNumericalTrouble,
                "numerical trouble: y infeasible; " + detail + certificate);
}

}  // namespace activeseat
