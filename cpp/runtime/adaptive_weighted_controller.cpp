#include "runtime/adaptive_weighted_controller.hpp"

#include <algorithm>
#include <cmath>

#include "common/config_error.hpp"

namespace activeseat {

static_assert(std::atomic<bool>::is_always_lock_free, "SetEnabled must be lock-free (RT-safe)");

void Validate(const AdaptiveWeightedConfig& c) {
  for (int i = 0; i < 4; ++i) RequireFinite("K[" + std::to_string(i) + "]", c.K[i]);
  RequirePositive("sample_time_s", c.sample_time_s);
  RequirePositive("omega_c_rad_per_s", c.omega_c_rad_per_s);
  RequirePositive("k1", c.k1);
  RequirePositive("k2", c.k2);
  RequirePositive("k3", c.k3);
  RequirePositive("k4", c.k4);
  if (c.filter_variant != FilterVariant::kA && c.filter_variant != FilterVariant::kB)
    throw ConfigError("filter_variant", "= " + std::to_string(static_cast<int>(c.filter_variant)) +
                                            " (not a FilterVariant)");
  if (c.rho_form != RhoForm::kGaussian && c.rho_form != RhoForm::kRational)
    throw ConfigError("rho_form",
                      "= " + std::to_string(static_cast<int>(c.rho_form)) + " (not a RhoForm)");
  if (!(c.a_rho > 0.0 && c.a_rho <= 1.0))
    throw ConfigError("a_rho", "= " + FormatValue(c.a_rho) + " (must be in (0, 1])");
  RequirePositive("b_rho_m", c.b_rho_m);
  RequirePositive("fixed_rho", c.fixed_rho);
  if (c.gain_schedule != GainSchedule::kConstant &&
      c.gain_schedule != GainSchedule::kStoppingPoint &&
      c.gain_schedule != GainSchedule::kDeformation)
    throw ConfigError("gain_schedule", "= " + std::to_string(static_cast<int>(c.gain_schedule)) +
                                           " (not a GainSchedule)");
  for (int i = 0; i < 4; ++i) RequireFinite("K_stroke[" + std::to_string(i) + "]", c.K_stroke[i]);
  RequirePositive("schedule_width_m", c.schedule_width_m);
  RequireFinite("schedule_width_m", c.schedule_width_m);
  if (!(c.schedule_exponent >= 1.0 && c.schedule_exponent <= 16.0))
    throw ConfigError("schedule_exponent",
                      "= " + FormatValue(c.schedule_exponent) + " (must be in [1, 16])");
  RequirePositive("stopping_deceleration_m_per_s2", c.stopping_deceleration_m_per_s2);
  RequireFinite("stopping_deceleration_m_per_s2", c.stopping_deceleration_m_per_s2);
  RequirePositive("rate_filter_hz", c.rate_filter_hz);
  const double nyquist_hz = 0.5 / c.sample_time_s;
  if (!(c.rate_filter_hz < nyquist_hz))
    throw ConfigError("rate_filter_hz", "= " + FormatValue(c.rate_filter_hz) +
                                            " (must be below the Nyquist frequency " +
                                            FormatValue(nyquist_hz) + " Hz)");
  if (c.acceleration_source != AccelerationSource::kDriver &&
      c.acceleration_source != AccelerationSource::kSeat)
    throw ConfigError("acceleration_source",
                      "= " + std::to_string(static_cast<int>(c.acceleration_source)) +
                          " (not an AccelerationSource)");
  RequirePositive("u_max_V", c.u_max_V);
  RequireNonNegative("friction_compensation_V", c.friction_compensation_V);
  RequireFinite("friction_compensation_V", c.friction_compensation_V);
  RequirePositive("friction_compensation_velocity_m_per_s",
                  c.friction_compensation_velocity_m_per_s);
  if (!(c.slew_rate_V_per_s > 0.0))  // +inf (off) allowed; NaN, 0 and negative are not
    throw ConfigError("slew_rate_V_per_s",
                      "= " + FormatValue(c.slew_rate_V_per_s) + " (must be > 0, inf for off)");
  RequireNonNegative("enable_ramp_s", c.enable_ramp_s);
}

AdaptiveWeightedController::AdaptiveWeightedController(const AdaptiveWeightedConfig& config)
    : cfg_(config), rate_(config.rate_filter_hz) {
  Validate(cfg_);
  const double T = cfg_.sample_time_s;
  const double wc = cfg_.omega_c_rad_per_s;
  x3_gain_ = cfg_.k1 / cfg_.k2;
  x4_gain_ = cfg_.k3 / cfg_.k4;
  p3_unit_T_ = cfg_.k2 * wc * T;
  g3_fixed_ = -std::expm1(-p3_unit_T_);
  g4_ = -std::expm1(-cfg_.k4 * wc * T);
  alpha_step_ = cfg_.enable_ramp_s > 0.0 ? T / cfg_.enable_ramp_s : INFINITY;
  slew_step_V_ = cfg_.slew_rate_V_per_s * T;
  for (int i = 0; i < 4; ++i) dK_[i] = cfg_.K_stroke[i] - cfg_.K[i];
  Reset();
}

std::string AdaptiveWeightedController::name() const {
  return cfg_.adaptive_rho ? "adaptive_weighted" : "fixed_weight";
}

void AdaptiveWeightedController::Reset() noexcept {
  rate_.Reset();
  enabled_.store(cfg_.start_enabled, std::memory_order_relaxed);
  alpha_ = cfg_.start_enabled ? 1.0 : 0.0;
  primed_ = false;
  x3_ = x4_ = u_prev_ = 0.0;
  sig_ = AdaptiveWeightedSignals{};
  sig_.rho = cfg_.adaptive_rho ? 1.0 : cfg_.fixed_rho;
  sig_.enable_gain = alpha_;
}

ControlOutput AdaptiveWeightedController::Invalid(const SensorSignals& s, double x,
                                                  double a) noexcept {
  // Safe command 0; states held; re-initialise and ramp in again on the next valid sample.
  primed_ = false;
  rate_.Reset();
  alpha_ = 0.0;
  u_prev_ = 0.0;
  sig_.time_s = s.time_s;
  sig_.deformation_m = x;
  sig_.acceleration_m_per_s2 = a;
  sig_.enable_gain = 0.0;
  sig_.command_V = 0.0;
  sig_.saturated = sig_.slew_limited = false;
  sig_.status = ControlStatus::kInvalidInput;
  ControlOutput out;
  out.command_V = 0.0;
  out.rho = NAN;
  out.status = ControlStatus::kInvalidInput;
  return out;
}

ControlOutput AdaptiveWeightedController::Step(const SensorSignals& s) noexcept {
  const double x = s.seat_displacement_m - s.platform_displacement_m;
  const double a = cfg_.acceleration_source == AccelerationSource::kDriver
                       ? s.driver_acceleration_m_per_s2
                       : s.seat_acceleration_m_per_s2;
  const double T = cfg_.sample_time_s;
  if (!std::isfinite(x) || !std::isfinite(a) || !(std::abs(s.sample_time_s - T) <= 1e-9 * T))
    return Invalid(s, x, a);

  const double rho =
      cfg_.adaptive_rho ? Rho(x, cfg_.a_rho, cfg_.b_rho_m, cfg_.rho_form) : cfg_.fixed_rho;
  const bool variant_a = cfg_.filter_variant == FilterVariant::kA;
  // G1 input and its DC target: variant A filters a (DC gain k1/k2 for every ρ), variant B ρ·a.
  const double x3_target = x3_gain_ * (variant_a ? a : rho * a);
  const double x4_target = x4_gain_ * x;
  // Tentative filter states (committed only if the command is finite).
  double x3, x4;
  const double xdot = rate_.Step(x, T);
  if (!primed_) {
    x3 = x3_target;
    x4 = x4_target;
  } else {
    const double g3 = variant_a ? -std::expm1(-rho * p3_unit_T_) : g3_fixed_;
    x3 = x3_ + g3 * (x3_target - x3_);
    x4 = x4_ + g4_ * (x4_target - x4_);
  }

  double u_law =
      cfg_.K[0] * x + cfg_.K[1] * xdot + cfg_.K[2] * x3 + cfg_.K[3] * x4 +
      cfg_.friction_compensation_V * std::tanh(xdot / cfg_.friction_compensation_velocity_m_per_s);
  double sched = 0.0, sigma = 1.0;
  if (cfg_.gain_schedule != GainSchedule::kConstant) {
    // K(σ)·ξ = K·ξ + (1 − σ)·(K_stroke − K)·ξ; kConstant skips this, so version-1 files run
    // bit-identical to the constant-K law.
    sched = cfg_.gain_schedule == GainSchedule::kStoppingPoint
                ? StoppingPoint(x, xdot, cfg_.stopping_deceleration_m_per_s2)
                : x;
    sigma = StrokeSchedule(sched, cfg_.schedule_width_m, cfg_.schedule_exponent);
    u_law += (1.0 - sigma) * (dK_[0] * x + dK_[1] * xdot + dK_[2] * x3 + dK_[3] * x4);
  }
  if (!std::isfinite(u_law)) return Invalid(s, x, a);
  primed_ = true;
  x3_ = x3;
  x4_ = x4;

  const double u_sat = std::clamp(u_law, -cfg_.u_max_V, cfg_.u_max_V);
  alpha_ = enabled() ? std::min(1.0, alpha_ + alpha_step_) : std::max(0.0, alpha_ - alpha_step_);
  const double u_ramped = alpha_ * u_sat;
  double u = u_ramped;
  if (std::isfinite(slew_step_V_))
    u = u_prev_ + std::clamp(u_ramped - u_prev_, -slew_step_V_, slew_step_V_);
  u_prev_ = u;

  sig_.time_s = s.time_s;
  sig_.deformation_m = x;
  sig_.deformation_rate_m_per_s = xdot;
  sig_.acceleration_m_per_s2 = a;
  sig_.rho = rho;
  sig_.schedule_signal_m = sched;
  sig_.sigma = sigma;
  sig_.x3_m_per_s2 = x3;
  sig_.x4_m = x4;
  sig_.command_unsaturated_V = u_law;
  sig_.enable_gain = alpha_;
  sig_.command_V = u;
  sig_.saturated = u_sat != u_law;
  sig_.slew_limited = u != u_ramped;
  // kSaturated only when a limit changed the command actually sent.
  sig_.status = (sig_.saturated && alpha_ > 0.0) || sig_.slew_limited ? ControlStatus::kSaturated
                                                                      : ControlStatus::kOk;

  ControlOutput out;
  out.command_V = u;
  out.rho = rho;
  out.status = sig_.status;
  return out;
}

}  // namespace activeseat
