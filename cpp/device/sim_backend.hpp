// The `sim` backend: the nonlinear seat plant in the loop, one plant period per read.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "device/calibration.hpp"
#include "device/io_backend.hpp"
#include "plant/excitation.hpp"
#include "plant/plant_params.hpp"
#include "plant/seat_plant.hpp"
#include "sim/plant_integrator.hpp"

namespace activeseat {

/// Settings of SimBackend.
struct SimBackendConfig {
  PlantParams plant;             ///< the simulated rig (validated by SeatPlant)
  double sample_time_s = 0.002;  ///< T_s, the device sample period [s], finite and > 0.
  /// Actuation delay τ from a command's write to its effect on the drive [s], finite, >= 0 and
  /// <= 64·T_s; NaN (default) = the plant's τ̄ (ActuatorParams::tau_bar_s), as in Simulate.
  double delay_s = NAN;
  int substeps = 8;  ///< RK4 steps per sample, 1..1000 (the simulator's default).
  /// The device's ADC/DAC: plant signals become counts through Calibration::ToCounts (so the loop
  /// sees the quantisation of the real converters) and written DAC counts become volts through
  /// CountsToCommand.
  CalibrationConfig calibration;
  PlantState initial_state{};  ///< state at t = 0 (relative coordinates), default at rest
};

/// Throws ConfigError naming the first invalid field (plant fields are prefixed "plant.").
void Validate(const SimBackendConfig& config);

/// The plant model of cpp/plant, integrated by the simulator's fixed-step RK4 (Rk4Integrator,
/// with every delayed-command switch a breakpoint, as in Simulate), behind the IoBackend
/// interface. Each read() advances the plant by one sample period and returns sample k at
/// t_k = k·T_s (seq = k): x_b from the excitation, x_s = x_b + x, ẍ_s and ẍ_d from the plant's
/// right-hand side, as ADC counts. The command written after sample k, u_k = CountsToCommand(
/// dac_counts) (0 when the drive is disabled), reaches the actuator at t_k + τ and is held (a
/// cycle without write holds the previous command, like a DAC). The backend does not pace the
/// loop: with a FakeClock the loop runs as fast as the plant integrates, with MonotonicClock in
/// real time. read/write/write_safe are RT-safe (all memory is allocated in configure).
/// `excitation` must outlive the backend.
class SimBackend final : public IoBackend {
 public:
  SimBackend(const SimBackendConfig& config, const Excitation& excitation);

  ReadStatus read(SensorSample& sample, std::int64_t timeout_ns) noexcept override;
  WriteStatus write(const Command& command) noexcept override;
  WriteStatus write_safe() noexcept override;
  /// Brings the plant back to rest (relative state 0: the seat at its mid position, still,
  /// following the platform), the delayed commands and the held command to 0 V, and the
  /// backend healthy again, at the current plant time (the sample clock and the platform motion
  /// go on; the next sample is the next in sequence). The supervisor's reset can then clear a
  /// read_error of a diverged plant. RT-safe (no allocation). Returns true once configured.
  bool ResetFault() noexcept override;
  /// Resets done by ResetFault.
  std::uint64_t plant_resets() const noexcept { return plant_resets_; }
  BackendCapabilities caps() const noexcept override { return {false, false}; }
  std::string name() const override { return "sim"; }

  /// The plant state at the latest sample (relative coordinates).
  const PlantState& state() const noexcept;
  /// The command voltage currently held at the DAC [V].
  double held_command_V() const noexcept { return u_hold_; }
  /// Samples produced so far.
  std::uint64_t samples() const noexcept { return k_; }
  /// False once the integrator failed or the state left the physical range; read() then
  /// reports kError until ResetFault.
  bool healthy() const noexcept { return healthy_; }

 protected:
  BackendResult OnConfigure() override;
  BackendResult OnActivate() override;
  BackendResult OnDeactivate() override;
  BackendResult OnShutdown() override;

 private:
  SimBackendConfig cfg_;
  const Excitation& excitation_;
  Calibration cal_;
  std::unique_ptr<SeatPlant> plant_;
  std::unique_ptr<PlantIntegrator> integ_;
  std::vector<double> history_;  // u_j at history_[j % size]
  long delay_whole_ = 0;         // m = floor(τ/T)
  double delay_frac_s_ = 0.0;    // r = τ − m·T
  std::uint64_t k_ = 0;          // samples produced
  double u_hold_ = 0.0;
  bool enabled_ = false;
  bool healthy_ = true;
  std::uint64_t plant_resets_ = 0;
};

}  // namespace activeseat
