#include "device/sim_backend.hpp"

#include <cmath>

#include "common/config_error.hpp"
#include "sim/rk4_integrator.hpp"

namespace activeseat {

void Validate(const SimBackendConfig& c) {
  Prefixed("plant.", [&] { Validate(c.plant); });
  RequirePositive("sample_time_s", c.sample_time_s);
  if (!std::isnan(c.delay_s)) {
    RequireNonNegative("delay_s", c.delay_s);
    if (c.delay_s > 64 * c.sample_time_s)
      throw ConfigError("delay_s", "= " + FormatValue(c.delay_s) + " (must be <= 64 samples)");
  }
  if (c.substeps < 1 || c.substeps > 1000)
    throw ConfigError("substeps", "= " + std::to_string(c.substeps) + " (must be in [1, 1000])");
  Validate(c.calibration);
  for (int i = 0; i < kNumPlantStates; ++i)
    RequireFinite("initial_state[" + std::to_string(i) + "]", c.initial_state[i]);
}

SimBackend::SimBackend(const SimBackendConfig& config, const Excitation& excitation)
    : cfg_(config), excitation_(excitation), cal_(config.calibration) {
  Validate(cfg_);
}

BackendResult SimBackend::OnConfigure() {
  plant_ = std::make_unique<SeatPlant>(cfg_.plant);
  integ_ =
      std::make_unique<Rk4Integrator>(*plant_, excitation_, cfg_.sample_time_s / cfg_.substeps);
  const double T = cfg_.sample_time_s;
  const double tau = std::isnan(cfg_.delay_s) ? cfg_.plant.actuator.tau_bar_s : cfg_.delay_s;
  delay_whole_ = static_cast<long>(std::floor(tau / T + 1e-9));
  delay_frac_s_ = tau - delay_whole_ * T;
  if (delay_frac_s_ < 1e-9 * T) delay_frac_s_ = 0.0;
  history_.assign(static_cast<std::size_t>(delay_whole_) + 3, 0.0);
  PlantState s0 = cfg_.initial_state;
  FrictionMode mode0 = FrictionMode::kSlipPositive;
  if (plant_->uses_friction_modes()) {
    if (s0[kDeformationRate] == 0.0)
      mode0 = plant_->ModeAtRest(s0, 0.0, excitation_.Evaluate(0.0));
    else if (s0[kDeformationRate] < 0.0)
      mode0 = FrictionMode::kSlipNegative;
  }
  integ_->Reset(0.0, s0, mode0);
  k_ = 0;
  u_hold_ = 0.0;
  enabled_ = false;
  healthy_ = true;
  return {BackendStatus::kOk, "sim: plant '" + cfg_.plant.name + "', RK4 " +
                                  std::to_string(cfg_.substeps) + " substeps, delay " +
                                  FormatValue(tau) + " s"};
}

BackendResult SimBackend::OnActivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult SimBackend::OnDeactivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult SimBackend::OnShutdown() {
  integ_.reset();
  plant_.reset();
  return {BackendStatus::kOk, "ok"};
}

const PlantState& SimBackend::state() const noexcept {
  static const PlantState rest{};
  return integ_ ? integ_->state() : rest;
}

ReadStatus SimBackend::read(SensorSample& sample, std::int64_t) noexcept {
  if (!configured() || !integ_) return ReadStatus::kNotReady;
  if (!healthy_) return ReadStatus::kError;
  const double T = cfg_.sample_time_s;
  const std::size_t n = history_.size();
  if (k_ > 0) {
    // Advance [t_{k-1}, t_k): u_{k-2-m} until t_{k-1} + r, then u_{k-1-m}.
    const long k = static_cast<long>(k_);
    history_[static_cast<std::size_t>(k - 1) % n] = u_hold_;
    auto u_at = [&](long j) { return j < 0 ? 0.0 : history_[static_cast<std::size_t>(j) % n]; };
    const double t_prev = (k - 1) * T;
    bool ok = true;
    if (delay_frac_s_ > 0.0)
      ok = integ_->Advance(t_prev + delay_frac_s_, u_at(k - 2 - delay_whole_));
    if (ok) ok = integ_->Advance(k * T, u_at(k - 1 - delay_whole_));
    const PlantState& s = integ_->state();
    const double h = cfg_.plant.scissor.h0_m + s[kDeformation];
    bool finite = true;
    for (double v : s) finite = finite && std::isfinite(v);
    if (!ok || !finite || !(h > 0.0 && h < cfg_.plant.scissor.arm_length_m)) {
      healthy_ = false;
      return ReadStatus::kError;
    }
  }
  const double t = static_cast<double>(k_) * T;
  // The command acting at t_k (for the accelerations), as in Simulate: the newest u_j with
  // t_j + τ <= t_k, i.e. j = k − m (r = 0) or k − m − 1; u_k itself is not written yet.
  const long k = static_cast<long>(k_);
  long j = k - delay_whole_ - (delay_frac_s_ > 0.0 ? 1 : 0);
  if (j > k - 1) j = k - 1;
  const double u_now = j < 0 ? 0.0 : history_[static_cast<std::size_t>(j) % n];
  const PlantState& s = integ_->state();
  const PlatformMotion pm = excitation_.Evaluate(t);
  PlantState ds;
  PlantOutputs out;
  plant_->Derivative(s, integ_->mode(), u_now, pm, &ds, &out);
  sample.seq = static_cast<std::uint32_t>(k_);
  sample.t_device_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  sample.status = enabled_ ? kStatusDriveEnabled : 0u;
  sample.last_command_seq = static_cast<std::uint32_t>(k_ > 0 ? k_ - 1 : 0);
  sample.raw_counts[kChannelPlatformDisplacement] =
      cal_.ToCounts(kChannelPlatformDisplacement, pm.displacement_m);
  sample.raw_counts[kChannelSeatDisplacement] =
      cal_.ToCounts(kChannelSeatDisplacement, pm.displacement_m + s[kDeformation]);
  sample.raw_counts[kChannelSeatAcceleration] =
      cal_.ToCounts(kChannelSeatAcceleration, out.seat_acceleration_m_per_s2);
  sample.raw_counts[kChannelDriverAcceleration] =
      cal_.ToCounts(kChannelDriverAcceleration, out.driver_acceleration_m_per_s2);
  ++k_;
  return ReadStatus::kOk;
}

WriteStatus SimBackend::write(const Command& command) noexcept {
  if (!active()) return WriteStatus::kNotActive;
  enabled_ = command.drive_enable;
  u_hold_ = command.drive_enable ? cal_.CountsToCommand(command.dac_counts) : 0.0;
  return WriteStatus::kOk;
}

bool SimBackend::ResetFault() noexcept {
  if (!configured() || !integ_) return false;
  // read() integrates [t_{k-1}, t_k) before it returns sample k = k_: restart from rest at
  // t_{k-1} (t_0 before the first sample), with no command in the delay line.
  const double T = cfg_.sample_time_s;
  const double t = k_ > 0 ? static_cast<double>(k_ - 1) * T : 0.0;
  for (double& u : history_) u = 0.0;
  u_hold_ = 0.0;
  enabled_ = false;
  const PlantState rest{};
  const FrictionMode mode = plant_->uses_friction_modes()
                                ? plant_->ModeAtRest(rest, 0.0, excitation_.Evaluate(t))
                                : FrictionMode::kSlipPositive;
  integ_->Reset(t, rest, mode);
  healthy_ = true;
  ++plant_resets_;
  return true;
}

WriteStatus SimBackend::write_safe() noexcept {
  if (!configured()) return WriteStatus::kNotReady;
  enabled_ = false;
  u_hold_ = 0.0;
  return WriteStatus::kOk;
}

}  // namespace activeseat
