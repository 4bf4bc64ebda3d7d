// SdpSolver backend on the project's own primal-dual interior-point method (ipm_kernel.hpp):
// homogeneous self-dual embedding, Nesterov–Todd scaling, Mehrotra predictor–corrector, Schur
// complement assembled block by block from low-rank splittings of the sparse data matrices.
#pragma once

#include <string>

#include "synthesis/ipm_kernel.hpp"
#include "synthesis/sdp_solver.hpp"

namespace activeseat {

/// Solves an SdpProblem with the Eigen interior-point kernel (RunIpm). The outcome follows the
/// same contract as DsdpSolver:
/// - blocks without variables are only checked by eigenvalues; variables in no block are set to
///   0, or to the y bound in their descent direction (the problem is then kUnbounded);
/// - every block is exactly equilibrated by a power of two (its largest coefficient entry), the
///   objective by a power of two, which changes neither the feasible set nor the minimiser;
/// - every block is tightened to F_b(y) ⪰ δ_b·I on its rows with data, δ_b = 0.01 ×
///   SdpOptions::feasibility_tolerance × BlockScale(b), and solved again with 0.1 × if the
///   kernel's y is still not strictly feasible: the kernel's iterates meet their LMIs only up to a
///   residual, and an optimum on the boundary (a γ bound, an active constraint) would otherwise be
///   returned slightly outside, where DSDP's dual-scaling iterates are strictly inside. This moves
///   the optimum by O(δ) (about 1e-5 relative in γ on the Theorem 2 problems);
/// - the status comes from the recomputed block eigenvalues at y, the y bound and the kernel's
///   stop: kSolved needs a verified-feasible y and a converged kernel (or a relative gap within
///   SdpOptions::accept_gap_tolerance after an early stop);
/// - kInfeasible needs the kernel's dual Z to pass a Farkas check on the original data with Eigen
///   (SdpSolution::infeasibility_radius ≥ y_bound);
/// - kUnbounded needs a ray of the kernel and a feasible point of the feasibility problem, whose
///   sum at the y bound is verified feasible by eigenvalues.
/// The y box is not imposed inside the kernel (the embedding detects unboundedness itself).
/// Stateless and thread-safe.
class IpmSolver : public SdpSolver {
 public:
  /// "ipm".
  std::string name() const override { return "ipm"; }
  /// See SdpSolver::Solve().
  SdpSolution Solve(const SdpProblem& problem, const SdpOptions& options) const override;
  /// Solve() that also returns the kernel's time per phase in `profile` (if not null), summed
  /// over the kernel runs of this solve.
  SdpSolution SolveProfiled(const SdpProblem& problem, const SdpOptions& options,
                            IpmProfile* profile) const;
};

}  // namespace activeseat
