// Scissor mechanism kinematics and statics (math.md §4, eqs. 36–41).
#pragma once

#include <cmath>

#include "plant/plant_params.hpp"

namespace activeseat {

/// Single scissor, arms of length L crossing at mid-points, height h = L·sinθ between pivots,
/// horizontal span s(h) = √(L² − h²). Constants only; all methods are pure and RT-safe.
class Scissor {
 public:
  explicit Scissor(const ScissorParams& p)
      : p_(p),
        factor_(p.motor_at_centre_pivot ? 2.0 : 1.0),
        s0_(std::sqrt(p.arm_length_m * p.arm_length_m - p.h0_m * p.h0_m)),
        f_up0_(UpwardForce(p.h0_m)) {}

  const ScissorParams& params() const noexcept { return p_; }

  /// s(h) = √(L² − h²), horizontal span [m]. Requires 0 < h < L.
  double Span(double h_m) const noexcept {
    return std::sqrt(p_.arm_length_m * p_.arm_length_m - h_m * h_m);
  }

  /// Eq. (39): k_u(h) = f·i·k_T/√(L² − h²) [N/V], f = 2 at the centre pivot (eq. 36), 1 at a hinge.
  double ForceGain(double h_m) const noexcept {
    return factor_ * p_.gear_ratio * p_.k_T_N_m_per_V / Span(h_m);
  }

  /// Eq. (36): vertical force from motor torque T_m [N·m]: F = f·i·T_m/√(L² − h²).
  double ForceFromTorque(double h_m, double torque_N_m) const noexcept {
    return factor_ * p_.gear_ratio * torque_N_m / Span(h_m);
  }

  /// Horizontal spring force F_sp(h) = F_sp0 + k_h·(s(h) − s(h0)) [N].
  double SpringForce(double h_m) const noexcept {
    return p_.preload_N + p_.k_h_N_per_m * (Span(h_m) - s0_);
  }

  /// Eq. (40): vertical supporting force F_up(h) = F_sp(h)·h/√(L² − h²) [N].
  double UpwardForce(double h_m) const noexcept { return SpringForce(h_m) * h_m / Span(h_m); }

  /// Eq. (40): restoring force F_k(h) = F_up(h0) − F_up(h) [N] (positive pushes the seat down).
  double RestoringForce(double h_m) const noexcept { return f_up0_ - UpwardForce(h_m); }

  /// RestoringForce(h) given s = Span(h) and 1/s (saves the square root in the plant's RHS).
  double RestoringForceFromSpan(double h_m, double span_m, double inv_span) const noexcept {
    return f_up0_ - (p_.preload_N + p_.k_h_N_per_m * (span_m - s0_)) * h_m * inv_span;
  }

  /// ForceGain(h) given 1/Span(h).
  double ForceGainFromInverseSpan(double inv_span) const noexcept {
    return factor_ * p_.gear_ratio * p_.k_T_N_m_per_V * inv_span;
  }

  /// Eq. (41): k_eq(h) = dF_k/dh = k_h·h²/(L² − h²) − F_sp(h)·L²/(L² − h²)^{3/2} [N/m].
  double EquivalentStiffness(double h_m) const noexcept {
    const double L2 = p_.arm_length_m * p_.arm_length_m;
    const double s = Span(h_m);
    return p_.k_h_N_per_m * h_m * h_m / (s * s) - SpringForce(h_m) * L2 / (s * s * s);
  }

 private:
  ScissorParams p_;
  double factor_;
  double s0_;
  double f_up0_;
};

}  // namespace activeseat
