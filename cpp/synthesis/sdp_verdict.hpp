// How every SdpSolver backend turns its run into an SdpSolution: the recomputed block
// eigenvalues decide feasibility, and infeasibility is reported only with a verified
// certificate (the contract of sdp_solver.hpp, written once for all backends).
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include "synthesis/sdp_solver.hpp"

namespace activeseat {

/// What a backend's run says, in backend-neutral terms.
struct SdpRunOutcome {
  std::string backend;           ///< "DSDP", "IPM": named in the messages
  bool ran = true;               ///< false: no block involves a variable, the backend did not run
  bool converged = false;        ///< the backend's own convergence test passed
  bool iteration_limit = false;  ///< it stopped at its iteration limit
  bool says_unbounded = false;   ///< it classified the problem as unbounded
  /// it stopped on its own infeasibility test (then a verified-feasible y with a small gap is
  /// not accepted as solved)
  bool says_infeasible = false;
  std::string detail;            ///< its stop report, ending in "; "
  std::string certificate_name;  ///< whose certificate excludes y, e.g. "DSDP's primal X"
};

/// Completes `s`, whose y, iterations and relative_gap the backend has set: objective, block
/// minimum eigenvalues and scales, status, message and solve_time_s (since `t0`).
/// `infeasibility_radius` is called only when y is infeasible (it computes the certificate's
/// radius on the original data).
SdpSolution FinishSdpSolution(const SdpProblem& problem, const SdpOptions& options,
                              const SdpRunOutcome& run,
                              const std::function<double()>& infeasibility_radius,
                              std::chrono::steady_clock::time_point t0, SdpSolution s);

/// `s` with `status`, `message` and solve_time_s since `t0` (the backends' early exits).
SdpSolution WithSdpStatus(SdpSolution s, SdpStatus status, std::string message,
                          std::chrono::steady_clock::time_point t0);

/// `v` as "%.3e" (the solver messages' number format).
std::string SdpSci(double v);

/// The largest power of two ≤ v (1 for v ≤ 0 or non-finite): dividing by it is exact.
double PowerOfTwoBelow(double v);

}  // namespace activeseat
