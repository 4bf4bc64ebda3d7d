#include "synthesis/sdp_backend.hpp"

#include "synthesis/dsdp_solver.hpp"
#include "synthesis/ipm_solver.hpp"

namespace activeseat {

const SdpSolver& SolverFor(SdpBackend backend) {
  static const DsdpSolver dsdp;
  static const IpmSolver ipm;
  switch (backend) {
    case SdpBackend::kDsdp:
      return dsdp;
    case SdpBackend::kIpm:
      return ipm;
  }
  return dsdp;
}

}  // namespace activeseat
