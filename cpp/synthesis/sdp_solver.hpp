// The solver-neutral SDP solver interface: options, outcome and the SdpSolver base class.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "common/config_error.hpp"
#include "synthesis/sdp_problem.hpp"

namespace activeseat {

/// Outcome of an SDP solve. Starts at kNotRun. Whatever the backend says, kSolved is only
/// reported when the returned y was verified feasible (every block's recomputed minimum
/// eigenvalue ≥ −SdpOptions::feasibility_tolerance times the block's data scale).
enum class SdpStatus {
  kNotRun,  ///< Solve() has not run
  kSolved,  ///< verified feasible and optimal to the gap tolerance
  /// no y with max|y_i| < SdpOptions::y_bound satisfies the blocks, by a verified certificate
  /// (see SdpSolution::infeasibility_radius); y holds the best point found
  kInfeasible,
  kUnbounded,         ///< the objective decreases without bound (a feasible y reached y_bound)
  kNumericalTrouble,  ///< the backend failed or stopped early without a verified solution
  kIterationLimit,    ///< SdpOptions::max_iterations reached (y may still be feasible)
};

/// Short lower-case name of `status`, e.g. "numerical_trouble".
inline const char* SdpStatusName(SdpStatus status) {
  switch (status) {
    case SdpStatus::kNotRun:
      return "not_run";
    case SdpStatus::kSolved:
      return "solved";
    case SdpStatus::kInfeasible:
      return "infeasible";
    case SdpStatus::kUnbounded:
      return "unbounded";
    case SdpStatus::kNumericalTrouble:
      return "numerical_trouble";
    case SdpStatus::kIterationLimit:
      return "iteration_limit";
  }
  return "unknown";
}

/// Which SdpSolver implementation a caller that picks the backend from its options uses (see
/// SolverFor() in sdp_backend.hpp). The backends share one contract (SdpStatus, SdpSolution).
enum class SdpBackend {
  kDsdp,  ///< DsdpSolver: DSDP 5.8, dual scaling (the default)
  kIpm,   ///< IpmSolver: the Eigen primal-dual interior-point method (NT, Mehrotra)
};

/// Short lower-case name of `backend`: "dsdp" or "ipm".
inline const char* SdpBackendName(SdpBackend backend) {
  switch (backend) {
    case SdpBackend::kDsdp:
      return "dsdp";
    case SdpBackend::kIpm:
      return "ipm";
  }
  return "unknown";
}

/// Options of SdpSolver::Solve(). Defaults suit small, reasonably scaled LMIs (entries and
/// solution of order 1e-3..1e3); scale the problem rather than loosening the tolerances.
struct SdpOptions {
  /// Relative duality-gap tolerance at which the backend stops (> 0).
  double gap_tolerance = 1e-8;
  /// Iteration cap of the interior-point method (≥ 1).
  int max_iterations = 200;
  /// Safeguard box |y_i| ≤ y_bound that keeps the backend's problem bounded (in (0, 1e30]). It
  /// is not a constraint of the model: a feasible solution with some |y_i| ≥ 0.999·y_bound is
  /// reported kUnbounded (an infeasible one kNumericalTrouble). State genuine bounds as linear
  /// inequalities instead.
  double y_bound = 1e7;
  /// Tolerance on the recomputed minimum eigenvalue of every block, relative to the block's
  /// data scale (≥ 0): for the status, y counts as feasible when every block b satisfies
  /// λ_min(F_b(y)) ≥ −feasibility_tolerance·SdpProblem::BlockScale(b).
  double feasibility_tolerance = 1e-8;
  /// When the backend stops early on a numerical condition (short steps, indefinite Schur
  /// matrix), a verified-feasible y is still reported kSolved if the relative gap is at most
  /// this (≥ gap_tolerance); otherwise the status is kNumericalTrouble.
  double accept_gap_tolerance = 1e-6;
  /// Backend used by callers that choose the solver from the options (the synthesis functions,
  /// through SolverFor()). A solver object called directly ignores this field.
  SdpBackend backend = SdpBackend::kDsdp;
};

/// Throws ConfigError naming the offending field unless `options` are valid.
inline void Validate(const SdpOptions& options) {
  RequirePositive("sdp_options.gap_tolerance", options.gap_tolerance);
  if (options.max_iterations < 1)
    throw ConfigError("sdp_options.max_iterations",
                      "= " + std::to_string(options.max_iterations) + " (must be >= 1)");
  RequirePositive("sdp_options.y_bound", options.y_bound);
  if (options.y_bound > 1e30)
    throw ConfigError("sdp_options.y_bound",
                      "= " + FormatValue(options.y_bound) + " (must be <= 1e30)");
  RequireNonNegative("sdp_options.feasibility_tolerance", options.feasibility_tolerance);
  RequirePositive("sdp_options.accept_gap_tolerance", options.accept_gap_tolerance);
  if (options.accept_gap_tolerance < options.gap_tolerance)
    throw ConfigError("sdp_options.accept_gap_tolerance",
                      "= " + FormatValue(options.accept_gap_tolerance) +
                          " (must be >= gap_tolerance = " + FormatValue(options.gap_tolerance) +
                          ")");
}

/// Result of SdpSolver::Solve(). The recomputed block eigenvalues, not the backend's flags, are
/// the source of truth: use SatisfiesBlocks() to check feasibility yourself.
struct SdpSolution {
  SdpStatus status = SdpStatus::kNotRun;   ///< outcome (see SdpStatus)
  std::string message = "SDP not solved";  ///< human-readable detail, names the backend's codes
  std::string solver;                      ///< backend name, e.g. "dsdp"
  Eigen::VectorXd y;                       ///< decision vector (size m; empty if never computed)
  double objective = std::nan("");         ///< cᵀy at the returned y
  double relative_gap = std::nan("");  ///< backend's |primal − dual| / (1 + |primal| + |dual|)
  /// Smallest eigenvalue of each block at y, recomputed with Eigen (size num_blocks()).
  Eigen::VectorXd block_min_eigenvalues;
  /// Data scale of each block, SdpProblem::BlockScale() (size num_blocks()).
  Eigen::VectorXd block_scales;
  /// Set when y is infeasible: no y with max|y_i| below this radius is feasible, by a Farkas
  /// certificate (the backend's primal X, checked with Eigen). kInfeasible requires a radius of
  /// at least SdpOptions::y_bound. 0 if no certificate was found, NaN if not computed.
  double infeasibility_radius = std::nan("");
  int iterations = 0;         ///< interior-point iterations
  double solve_time_s = 0.0;  ///< wall-clock time of Solve(), including assembly [s]

  /// True if y was computed and every block satisfies F(y) ⪰ −tol·I by the recomputed
  /// eigenvalues (independent of `status`).
  bool SatisfiesBlocks(double tol = 0.0) const {
    if (block_min_eigenvalues.size() == 0 || y.size() == 0) return false;
    for (Eigen::Index b = 0; b < block_min_eigenvalues.size(); ++b)
      if (!(block_min_eigenvalues(b) >= -tol)) return false;  // also false for NaN
    return true;
  }
  /// Smallest recomputed block eigenvalue (NaN if none).
  double MinEigenvalue() const {
    return block_min_eigenvalues.size() ? block_min_eigenvalues.minCoeff() : std::nan("");
  }
};

/// A backend that solves an SdpProblem. Implementations are stateless and thread-safe to call;
/// they throw ConfigError for an invalid problem or options and report every solver outcome
/// (infeasible, unbounded, numerical trouble, ...) as an SdpStatus, never by throwing.
class SdpSolver {
 public:
  virtual ~SdpSolver() = default;
  /// Backend name, e.g. "dsdp".
  virtual std::string name() const = 0;
  /// Solves `problem` with `options`. Throws ConfigError if either is invalid.
  virtual SdpSolution Solve(const SdpProblem& problem, const SdpOptions& options) const = 0;
};

}  // namespace activeseat
