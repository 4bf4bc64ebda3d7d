// The deformation-dependent weight ρ(x) of math.md §2.3, the way it enters the acceleration
// filter G1 (§2.2), and the stroke schedule σ of the scheduled gain (issue 13). Shared by the
// runtime controller and the synthesis (which includes it; it includes nothing of the synthesis).
#pragma once

#include <cmath>

namespace activeseat {

/// Functional form of the deformation-dependent weight ρ(x) (math.md §2.3). Both have
/// a_ρ < ρ(x) ≤ 1, ρ(0) = 1, even and decreasing in |x|.
enum class RhoForm {
  kGaussian,  ///< ρ(x) = a_ρ + (1 − a_ρ)·exp(−(x/b_ρ)²). [R] default.
  kRational,  ///< ρ(x) = (b_ρ² + a_ρ·x²)/(b_ρ² + x²). [R]
};

/// How ρ enters the acceleration filter G1 (math.md §2.2).
enum class FilterVariant {
  /// Eq. (7): G1(s; ρ) = k1·ρ·ω_c/(s + k2·ρ·ω_c): gain and bandwidth grow with ρ. [R] default.
  kA,
  /// Variant B: G1(s) = k1·ω_c/(s + k2·ω_c) applied to ρ·a: ρ is an input weight only, the pole
  /// stays at −k2·ω_c (for the Young-inequality route of math.md §3.6).
  kB,
};

/// Deformation-dependent weight ρ(x) of math.md §2.3 [-], RT-safe (no allocation, no throw):
///   Gaussian: ρ(x) = a_ρ + (1 − a_ρ)·exp(−(x/b_ρ)²)
///   rational: ρ(x) = (b_ρ² + a_ρ·x²)/(b_ρ² + x²)
/// Both give a_ρ < ρ(x) ≤ 1, ρ(0) = 1, ρ even and decreasing in |x|. `x_m` is the deformation
/// x = x_s − x_b [m]; requires b_ρ > 0 (checked by the callers' Validate, not here).
inline double Rho(double x_m, double a_rho, double b_rho_m, RhoForm form) noexcept {
  const double r = x_m / b_rho_m;
  const double r2 = r * r;
  if (form == RhoForm::kRational) return (1.0 + a_rho * r2) / (1.0 + r2);
  return a_rho + (1.0 - a_rho) * std::exp(-r2);
}

/// What schedules the gain of the deformation-scheduled law u = K(σ)·ξ,
/// K(σ) = σ·K + (1 − σ)·K_stroke, σ ∈ [0, 1] (issue 13).
enum class GainSchedule {
  /// σ ≡ 1: u = K·ξ, the paper's constant-K law (variants A and B; controller file version 1).
  kConstant,
  /// σ = exp(−(|x_p|/b_σ)^p) of the predicted stopping point x_p = x + ẋ·|ẋ|/(2·a_p): the
  /// deformation at which the seat would stop under a constant deceleration a_p. It reacts
  /// before the stroke is used up (scheduling on x alone reacts too late: near 15 mm the relative
  /// speed is already 0.6–0.7 m/s on EM3). Default of the scheduled design.
  kStoppingPoint,
  /// σ = exp(−(|x|/b_σ)^p): scheduled on the deformation alone.
  kDeformation,
};

/// Predicted stopping point x_p = x + ẋ·|ẋ|/(2·a_p) [m] of a deformation x [m] moving at ẋ
/// [m/s] under a constant deceleration a_p [m/s²] (> 0). RT-safe.
inline double StoppingPoint(double x_m, double xdot_m_per_s, double a_p_m_per_s2) noexcept {
  return x_m + xdot_m_per_s * std::abs(xdot_m_per_s) / (2.0 * a_p_m_per_s2);
}

/// The schedule σ(s) = exp(−(|s|/b_σ)^p) ∈ (0, 1] of a scheduling signal s [m] (x_p or x), with
/// width b_σ [m] (> 0) and exponent p (>= 1): σ = 1 (isolation) while |s| ≪ b_σ, σ → 0 (stroke
/// keeping) beyond; at |s| = b_σ, σ = e⁻¹. Smooth, so the command's step-to-step change stays
/// bounded. RT-safe.
inline double StrokeSchedule(double s_m, double width_m, double exponent) noexcept {
  return std::exp(-std::pow(std::abs(s_m) / width_m, exponent));
}

}  // namespace activeseat
