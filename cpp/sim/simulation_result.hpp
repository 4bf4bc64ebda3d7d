// The outcome of one simulation: status, message, timings and named signals.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace activeseat {

/// Outcome of a simulation. Starts at kNotRun.
enum class SimulationStatus {
  kNotRun,         ///< Simulate() has not run
  kOk,             ///< completed to t_end
  kSolverFailure,  ///< CVODE failed (message says why); signals hold what was computed
  kDiverged,       ///< the state left the physical range (non-finite or outside the scissor)
};

/// Names of the recorded signals, in column order of SimulationResult::signals.
/// Units: m, m/s, m/s², N, V; rho is dimensionless; friction_mode is 0 slip+, 1 slip−, 2 stick.
inline const std::vector<std::string>& SimulationSignalNames() {
  static const std::vector<std::string> names = {
      "platform_displacement", "platform_velocity", "platform_acceleration",
      "seat_displacement",     "seat_acceleration", "driver_acceleration",
      "deformation",           "deformation_rate",  "cushion_deflection",
      "actuator_force",        "command",           "delayed_command",
      "hysteresis_state",      "friction_force",    "damping_force",
      "end_stop_force",        "elastic_force",     "rho",
      "friction_mode"};
  return names;
}

/// Column indices into SimulationResult::signals (same order as SimulationSignalNames()).
enum SimulationSignal : int {
  kSigPlatformDisplacement = 0,
  kSigPlatformVelocity,
  kSigPlatformAcceleration,
  kSigSeatDisplacement,
  kSigSeatAcceleration,
  kSigDriverAcceleration,
  kSigDeformation,
  kSigDeformationRate,
  kSigCushionDeflection,
  kSigActuatorForce,
  kSigCommand,
  kSigDelayedCommand,
  kSigHysteresisState,
  kSigFrictionForce,
  kSigDampingForce,
  kSigEndStopForce,
  kSigElasticForce,
  kSigRho,
  kSigFrictionMode,
  kNumSimulationSignals
};

/// Signals sampled at the controller instants t_k (every `record_every`-th), plus bookkeeping.
struct SimulationResult {
  SimulationStatus status = SimulationStatus::kNotRun;  ///< outcome of the run
  std::string message = "simulation not run";           ///< what happened, in words
  std::vector<double> time;                             ///< t_k [s]
  Eigen::MatrixXd signals;        ///< rows: samples, columns: SimulationSignalNames()
  double wall_time_s = 0.0;       ///< elapsed wall-clock time of the run [s]
  double simulated_time_s = 0.0;  ///< simulated time reached [s]
  long num_steps = 0;             ///< integrator steps taken
  long num_rhs_evals = 0;         ///< right-hand-side evaluations
  long num_mode_switches = 0;     ///< friction mode changes (stick/slip)
  long num_reinits = 0;           ///< CVODE re-initialisations (0 for RK4)
  std::string integrator;         ///< "rk4" or "cvode"
  std::string controller;         ///< Controller::name()
  std::string excitation;         ///< Excitation::name()
};

}  // namespace activeseat
