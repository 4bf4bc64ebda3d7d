// The controller interface shared by the simulator and the rig daemon.
#pragma once

#include <cmath>
#include <string>

namespace activeseat {

/// What a controller sees at one sample instant: the signals a rig has (two laser displacement
/// sensors and accelerometers), all SI, positive upward.
struct SensorSignals {
  double time_s = 0.0;                        ///< t_k [s]
  double sample_time_s = 0.002;               ///< T_s [s]
  double platform_displacement_m = 0.0;       ///< x_b
  double seat_displacement_m = 0.0;           ///< x_s (absolute)
  double seat_acceleration_m_per_s2 = 0.0;    ///< ẍ_s
  double driver_acceleration_m_per_s2 = 0.0;  ///< ẍ_d (accelerometer on the driver/sandbag)
};

/// Status codes returned by RT-safe code (never exceptions).
enum class ControlStatus : int {
  kOk = 0,
  kSaturated = 1,     ///< command clipped to its limit
  kInvalidInput = 2,  ///< a non-finite sensor value; the command is the safe value 0
};

/// One controller step's result.
struct ControlOutput {
  double command_V = 0.0;  ///< u_k, the command sent to the servo drive [V]
  double rho = NAN;        ///< ρ(x) of the deformation-weighted design, NaN if not applicable
  ControlStatus status = ControlStatus::kOk;  ///< outcome of the step
};

/// A sampled-data controller. `Step` is RT-safe: noexcept, allocation-free and lock-free after
/// construction; it is called once per sample with the sensor values, and the command is held
/// (zero-order hold) until the next sample. `Reset` returns the internal state to rest.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Returns internal state to rest. RT-safe.
  virtual void Reset() noexcept = 0;
  /// One sample: sensors in, command out. RT-safe.
  virtual ControlOutput Step(const SensorSignals& sensors) noexcept = 0;
  /// Short description, e.g. "passive".
  virtual std::string name() const = 0;
  /// T_s, the sample period this controller is discretised for [s]. NaN (the default) means the
  /// controller works at any rate (it reads SensorSignals::sample_time_s, or is memoryless). The
  /// simulator refuses to run a controller whose finite T_s differs from its own sample period
  /// (ConfigError naming "controller.sample_time_s"). RT-safe.
  virtual double sample_time_s() const noexcept { return NAN; }
};

/// The passive baseline: always commands 0 V. RT-safe.
class PassiveController final : public Controller {
 public:
  void Reset() noexcept override {}
  ControlOutput Step(const SensorSignals&) noexcept override { return {}; }
  std::string name() const override { return "passive"; }
};

}  // namespace activeseat
