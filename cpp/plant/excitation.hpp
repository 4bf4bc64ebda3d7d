// Prescribed vertical motion of the platform (cab floor) that drives the seat.
#pragma once

#include <string>
#include <vector>

namespace activeseat {

/// Platform (floor) kinematics at one instant: x_b, ẋ_b, ẍ_b (positive upward).
struct PlatformMotion {
  double displacement_m = 0.0;         ///< x_b [m]
  double velocity_m_per_s = 0.0;       ///< ẋ_b [m/s]
  double acceleration_m_per_s2 = 0.0;  ///< ẍ_b [m/s²]
};

/// One dwell of a stepped-sine test: a sine of `frequency_hz` from `start_s` to `end_s`; the
/// response is evaluated from `start_s + settle_s` to `end_s` (an integer number of periods).
struct SineDwell {
  double frequency_hz = 0.0;                     ///< dwell frequency [Hz]
  double acceleration_amplitude_m_per_s2 = 0.0;  ///< acceleration amplitude [m/s²]
  double start_s = 0.0;                          ///< start of the dwell [s]
  double settle_s = 0.0;                         ///< settling time before measuring [s]
  double end_s = 0.0;                            ///< end of the dwell [s]
};

/// A prescribed platform motion x_b(t). Implementations are immutable after construction, so one
/// object may be shared by many simulations and threads. `Evaluate` is RT-safe: noexcept,
/// allocation-free and lock-free. Displacement, velocity and acceleration are mutually consistent
/// (exact derivatives of one another), which the integrators rely on.
class Excitation {
 public:
  virtual ~Excitation() = default;
  /// x_b, ẋ_b, ẍ_b at time `t_s` [s]. Before 0 and after duration_s() the platform is at rest at
  /// its boundary position unless the concrete class documents otherwise. RT-safe.
  virtual PlatformMotion Evaluate(double t_s) const noexcept = 0;
  /// Nominal duration [s]; the simulator's default end time.
  virtual double duration_s() const noexcept = 0;
  /// Short human-readable description, e.g. "sine 2 Hz, 1.5 m/s²".
  virtual std::string name() const = 0;
  /// Stepped-sine schedule, if this excitation is one (empty otherwise).
  virtual std::vector<SineDwell> dwells() const { return {}; }
};

}  // namespace activeseat
