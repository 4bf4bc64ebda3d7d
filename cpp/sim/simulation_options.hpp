// Options of the sampled-data simulator.
#pragma once

#include <cmath>
#include <cstdint>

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

/// White Gaussian measurement noise on the signals the controller sees (the recorded signals stay
/// the true ones). Each sample draws four standard normals in a fixed order (x_b, x_s, ẍ_s, ẍ_d)
/// from GaussianRng(seed), so equal seeds give equal runs and the streams do not shift when a
/// σ is 0. The noise is white at the sample rate: its one-sided PSD is 2σ²·T_s.
struct SensorNoise {
  /// σ of each laser displacement sensor (x_b and x_s, independent) [m], finite and >= 0.
  /// Default 0 (off). An ILD1302-100 has a repeatability of about 10 µm (device.md §5.1); the
  /// 16-bit conversion of a 100 mm range adds a quantisation σ of about 0.5 µm.
  double displacement_std_m = 0.0;
  /// σ of each accelerometer (ẍ_s and ẍ_d, independent) [m/s²], finite and >= 0. Default 0.
  double acceleration_std_m_per_s2 = 0.0;
  std::uint64_t seed = 1;  ///< seed of the noise stream
};

/// Simulation options. Validated by Simulate(); an invalid value throws ConfigError naming it.
struct SimulationOptions {
  double sample_time_s = 0.002;  ///< T_s, controller period [s], > 0 (500 Hz [T])
  double t_end_s = NAN;          ///< end time [s], > 0; NaN = the excitation's duration
  IntegratorKind integrator = IntegratorKind::kFixedStepRk4;  ///< fixed-step RK4 or CVODE
  int substeps = 8;             ///< RK4 steps per sample, 1..1000 (the step never exceeds T_s)
  double rtol = 1e-9;           ///< CVODE relative tolerance, > 0
  double atol = 1e-9;           ///< CVODE absolute tolerance per unit of state scale, > 0
  double max_step_s = NAN;      ///< CVODE largest step [s], <= T_s; NaN = T_s
  long max_num_steps = 100000;  ///< CVODE step limit per output interval
  int record_every = 1;         ///< record every n-th sample (>= 1)
  DelayProfile delay;           ///< actuation delay of each command
  SensorNoise sensor_noise;     ///< measurement noise seen by the controller (default none)
  PlantState initial_state{};   ///< state at t = 0 (relative coordinates), default at rest
};

}  // namespace activeseat
