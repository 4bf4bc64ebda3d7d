// The interface both plant integrators implement (fixed-step RK4 and CVODE).
#pragma once

#include <memory>
#include <string>

#include "plant/excitation.hpp"
#include "plant/seat_plant.hpp"
#include "sim/simulation_options.hpp"

namespace activeseat {

/// Integrator statistics, accumulated since construction.
struct IntegratorStats {
  long steps = 0;
  long rhs_evals = 0;
  long mode_switches = 0;
  long reinits = 0;
};

/// Advances the plant state between breakpoints with the delayed command held constant. The
/// simulator calls Advance once per interval between a sample instant and a delayed-input switch,
/// so the input is smooth inside every call. Workspace is allocated at construction.
class PlantIntegrator {
 public:
  virtual ~PlantIntegrator() = default;
  /// Sets time, state and friction mode.
  virtual void Reset(double t0_s, const PlantState& s0, FrictionMode mode) = 0;
  /// Integrates from time() to `t1_s` with the delayed command `u_delayed_V` held constant.
  /// Returns false on solver failure (see message()); the state is then the last good one.
  virtual bool Advance(double t1_s, double u_delayed_V) noexcept = 0;
  virtual double time() const noexcept = 0;
  virtual const PlantState& state() const noexcept = 0;
  virtual FrictionMode mode() const noexcept = 0;
  virtual const IntegratorStats& stats() const noexcept = 0;
  virtual std::string message() const = 0;
  virtual std::string name() const = 0;
};

/// Makes the integrator selected by `options.integrator` for `plant` driven by `excitation`
/// (both must outlive it).
std::unique_ptr<PlantIntegrator> MakeIntegrator(const SeatPlant& plant,
                                                const Excitation& excitation,
                                                const SimulationOptions& options);

}  // namespace activeseat
