// Options of the sampled-data simulator.
#pragma once

#include <cmath>

#include "plant/seat_plant.hpp"
#include "sim/delay_profile.hpp"

namespace activeseat {

/// Which integrator advances the plant between breakpoints.
enum class IntegratorKind {
  /// Fixed-step classical RK4 aligned to the sample grid, `substeps` steps per sample (steps are
  /// split at delayed-input switches). Stick/slip switches are located inside the step by
  /// regula falsi on the step length. The default: fast and deterministic.
  kFixedStepRk4,
  /// SUNDIALS CVODE, BDF with dense Newton, stop and re-initialise at every sample and every input
  /// switch, root functions for friction modes and end-stop contact. The reference.
  kCvode,
};

/// Simulation options. Validated by Simulate(); an invalid value throws ConfigError naming it.
struct SimulationOptions {
  double sample_time_s = 0.002;  ///< T_s, controller period [s], > 0 (500 Hz [T])
  double t_end_s = NAN;          ///< end time [s], > 0; NaN = the excitation's duration
  IntegratorKind integrator = IntegratorKind::kFixedStepRk4;
  int substeps = 8;             ///< RK4 steps per sample, 1..1000 (the step never exceeds T_s)
  double rtol = 1e-9;           ///< CVODE relative tolerance, > 0
  double atol = 1e-9;           ///< CVODE absolute tolerance per unit of state scale, > 0
  double max_step_s = NAN;      ///< CVODE largest step [s], <= T_s; NaN = T_s
  long max_num_steps = 100000;  ///< CVODE step limit per output interval
  int record_every = 1;         ///< record every n-th sample (>= 1)
  DelayProfile delay;           ///< actuation delay of each command
  PlantState initial_state{};   ///< state at t = 0 (relative coordinates), default at rest
};

}  // namespace activeseat
