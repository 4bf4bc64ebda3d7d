// SdpSolver backend on DSDP 5.8 (Benson & Ye's dual-scaling interior-point code, Debian
// libdsdp-dev).
#pragma once

#include <string>

#include "synthesis/sdp_solver.hpp"

namespace activeseat {

/// Solves an SdpProblem with DSDP 5.8. DSDP's form is the dual `max bᵀy s.t. C − Σ A_i y_i ⪰ 0`,
/// so each block is passed as C = F0, A_i = −F_i, with b = −c (packed lower-triangular sparse
/// storage, duplicates summed). DSDP is quiet (no monitor); since it prints its own errors and
/// can loop forever on extreme data, the problem is validated and, before DSDP sees it, exactly
/// equilibrated by powers of two: b by its largest entry, each block by the largest entry of its
/// A_i (or of C when C would exceed 1e30). Calls into DSDP are serialised with a process-wide
/// mutex (DSDP keeps global state).
///
/// Also before DSDP: blocks without variables are only checked by eigenvalues, and variables
/// that appear in no block are set to 0 (or to the y bound if their cost is nonzero, which makes
/// the problem kUnbounded). After DSDP the status comes from the recomputed block eigenvalues at
/// y, the y bound and DSDP's stop reason; kInfeasible additionally needs DSDP's primal X to
/// pass a Farkas check with Eigen (SdpSolution::infeasibility_radius ≥ y_bound). A stop on an
/// indefinite Schur matrix or short steps, common at LMI optima, still yields kSolved when y is
/// verified feasible and the gap is within SdpOptions::accept_gap_tolerance.
class DsdpSolver : public SdpSolver {
 public:
  /// "dsdp".
  std::string name() const override { return "dsdp"; }
  /// See SdpSolver::Solve().
  SdpSolution Solve(const SdpProblem& problem, const SdpOptions& options) const override;
};

}  // namespace activeseat
