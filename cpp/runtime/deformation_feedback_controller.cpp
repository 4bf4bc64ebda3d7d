#include "runtime/deformation_feedback_controller.hpp"

#include <algorithm>
#include <cmath>

#include "common/config_error.hpp"

namespace activeseat {

DeformationFeedbackController::DeformationFeedbackController(const DeformationFeedbackParams& p)
    : p_(p), rate_(p.rate_filter_hz) {
  RequireFinite("k_x_V_per_m", p.k_x_V_per_m);
  RequireFinite("k_xdot_V_s_per_m", p.k_xdot_V_s_per_m);
  RequireFinite("k_skyhook_V_s_per_m", p.k_skyhook_V_s_per_m);
  RequirePositive("rate_filter_hz", p.rate_filter_hz);
  RequirePositive("leak_hz", p.leak_hz);
  RequirePositive("u_max_V", p.u_max_V);
}

void DeformationFeedbackController::Reset() noexcept {
  rate_.Reset();
  primed_ = false;
  v_abs_ = a_prev_ = 0.0;
}

ControlOutput DeformationFeedbackController::Step(const SensorSignals& s) noexcept {
  ControlOutput out;
  const double x = s.seat_displacement_m - s.platform_displacement_m;
  const double a = s.seat_acceleration_m_per_s2;
  const double Ts = s.sample_time_s;
  if (!std::isfinite(x) || !std::isfinite(a) || !(Ts > 0.0)) {
    out.status = ControlStatus::kInvalidInput;
    return out;
  }
  if (!primed_) {
    a_prev_ = a;
    primed_ = true;
  }
  const double xdot = rate_.Step(x, Ts);
  // Leaky trapezoidal integration of the seat acceleration: v̇ = a − ω_l·v.
  const double wl = 2.0 * M_PI * p_.leak_hz;
  v_abs_ = ((2.0 - wl * Ts) * v_abs_ + Ts * (a + a_prev_)) / (2.0 + wl * Ts);
  a_prev_ = a;
  const double u =
      p_.k_x_V_per_m * x + p_.k_xdot_V_s_per_m * xdot + p_.k_skyhook_V_s_per_m * v_abs_;
  out.command_V = std::clamp(u, -p_.u_max_V, p_.u_max_V);
  if (out.command_V != u) out.status = ControlStatus::kSaturated;
  return out;
}

}  // namespace activeseat
