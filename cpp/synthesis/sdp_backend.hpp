// The choice of SdpSolver backend by SdpOptions::backend.
#pragma once

#include "synthesis/sdp_solver.hpp"

namespace activeseat {

/// The (stateless, thread-safe, process-lifetime) solver object of `backend`: DsdpSolver for
/// SdpBackend::kDsdp, IpmSolver for SdpBackend::kIpm.
const SdpSolver& SolverFor(SdpBackend backend);

}  // namespace activeseat
