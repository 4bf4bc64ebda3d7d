// Design data of the delay-dependent, constrained, vertex-robust H∞ synthesis (math.md §2, §3, §5).
//
// Every field carries its SI unit in its name, the paper's symbol, its admissible range and the
// source of its default as a provenance tag of math.md §0 ([T] stated in the paper, [A] assumed,
// [V] verified arithmetic, [R] reconstructed form).
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "plant/plant_params.hpp"
#include "runtime/deformation_weight.hpp"

namespace activeseat {

/// Closed interval [min, max] of an uncertain parameter. A degenerate interval (min == max) is a
/// nominal, certain parameter: it contributes one vertex value instead of two (math.md §3.5).
struct Interval {
  double min = 0.0;  ///< lower end
  double max = 0.0;  ///< upper end

  /// The degenerate interval [value, value].
  static Interval Point(double value) { return {value, value}; }
  bool IsDegenerate() const { return min == max; }
  bool Contains(double value) const { return min <= value && value <= max; }
};

/// Which interval [ρ_min, ρ_max] the LMI vertices span (math.md §2.3).
enum class RhoInterval {
  /// [a_ρ, 1]: globally valid, whatever the deformation. Default: it stays valid even if a
  /// disturbance beyond w_max drives the seat past x_max.
  kGlobal,
  /// [ρ(x_max), 1]: valid while |x| ≤ x_max, which constraint (33) guarantees for ‖w̃‖₂² ≤ w_max.
  kWithinStroke,
};

/// k_u(h0 ∓ x_max) from the scissor geometry, eq. (39): the interval of the command-to-force gain
/// over the stroke |x| ≤ x_max (k_u grows with h). [V] 39.52 / 43.18 N/V for the §5 geometry.
Interval ForceGainRange(const ScissorParams& scissor, double x_max_m);

/// Design data of Theorems 1–2: weighting filters (7)–(8), ρ(x) (§2.3), delay bound, energy bound,
/// ε grid, constraints (4)–(5), the polytopic parameter box (§3.5) and the numerical scaling.
/// Defaults are math.md §5 and the full robustness box of §3.5 (32 vertices); see
/// DesignSpecFromPlant and NominalDesignSpec for specs derived from a PlantParams.
struct DesignSpec {
  // ---- Weighting filters, eqs. (7)–(8) ---------------------------------------------------------
  /// ω_c, common cut-off of G1, G2 [rad/s], > 0. [A] 2π·8 = 50.27 (ISO 2631 peak sensitivity).
  double omega_c_rad_per_s = 2.0 * M_PI * 8.0;
  double k1 = 1.0;  ///< k1, G1 gain factor [-], > 0. [A]
  double k2 = 1.0;  ///< k2, G1 pole factor [-], > 0. [A] DC gain of G1 is k1/k2.
  double k3 = 1.0;  ///< k3, G2 gain factor [-], > 0. [A] 5–20 stiffens the design.
  double k4 = 1.0;  ///< k4, G2 pole factor [-], > 0. [A]
  FilterVariant filter_variant = FilterVariant::kA;  ///< how ρ enters G1. [R] math.md §2.2.

  // ---- Deformation weight ρ(x), §2.3 ----------------------------------------------------------
  /// a_ρ, lower bound of ρ [-], in (0, 1]; ρ_min > 0 is mandatory (at ρ = 0 the filter state of
  /// variant A is an uncontrollable integrator, math.md §2.3). 1 makes ρ ≡ 1. [A] 0.10.
  double a_rho = 0.10;
  /// b_ρ, deformation scale of ρ [m], > 0. [A] 0.02 → ρ(b_ρ) = 0.43, ρ(x_max) = 0.116.
  double b_rho_m = 0.02;
  RhoForm rho_form = RhoForm::kGaussian;            ///< form of ρ(x)
  RhoInterval rho_interval = RhoInterval::kGlobal;  ///< interval of ρ in the box

  // ---- Delay, disturbance energy, line search -------------------------------------------------
  /// τ̄, bound of the time-varying loop delay 0 ≤ τ(t) ≤ τ̄ [s], >= 0 (eq. 3). [A] 10 ms.
  /// τ̄ = 0 is the delay-free case: the N- and Z̄-columns of (32) vanish and must be dropped.
  double tau_bar_s = 0.010;
  /// w_max, energy bound ‖w̃‖₂² ≤ w_max of the *scaled* disturbance w̃ = W⁻¹w [-], > 0; with zero
  /// initial state β = γ²·w_max in (33). [A] 0.05 (bump-type energy).
  double w_max = 0.05;
  /// Grid of ε in the bound −X Z̄⁻¹ X ≤ ε² Z̄ − 2ε X of Theorem 2, each > 0, non-empty.
  /// [A] logspace(−2, 2, 9) (math.md §3.5); contains ε = 1 of §5.
  std::vector<double> epsilon_grid = {0.01, 0.0316227766016838, 0.1,  0.316227766016838,
                                      1.0,  3.16227766016838,   10.0, 31.6227766016838,
                                      100.0};

  // ---- Constraints (4)–(5) ---------------------------------------------------------------------
  double x_max_m = 0.04;   ///< x_max, stroke limit |x| ≤ x_max of (4) [m], > 0. [A]
  double F_max_N = 400.0;  ///< F_max, force capacity |F_a| ≤ F_max of (5) [N], > 0. [T]
  /// k̄_u, gain envelope max_{|x|≤x_max} k_u = k_u(h0 + x_max) [N/V], >= k_u_N_per_V.max; gives
  /// the command bound u_max = F_max/k̄_u (§1.4). [V] 43.18 N/V.
  double k_u_envelope_N_per_V = ForceGainRange(ScissorParams{}, EndStopParams{}.x_max_m).max;

  // ---- Parameter box, §3.5 (degenerate intervals for a nominal design) -------------------------
  /// m_s, suspended seat-frame mass [kg], >= 0; the integrated mass is m = m_d + m_s. [A] 15.
  double m_s_kg = 15.0;
  /// m_d, driver mass [kg], min > 0. [T] 52 (−20 %) to 65 (nominal).
  Interval m_d_kg{52.0, 65.0};
  /// k_s, suspension stiffness [N/m], min > 0. [T] 4500 (nominal) to 5400 (+20 %).
  Interval k_s_N_per_m{4500.0, 5400.0};
  /// c_s, suspension damping c_eq [N·s/m], min >= 0. [T] 426 (nominal) to 554 (+30 %).
  Interval c_s_N_s_per_m{426.0, 554.0};
  /// k_u, command-to-force gain [N/V], min > 0. [V] k_u(h0 ∓ x_max) = 39.52 / 43.18 (eq. 39).
  Interval k_u_N_per_V = ForceGainRange(ScissorParams{}, EndStopParams{}.x_max_m);

  // ---- Cost -----------------------------------------------------------------------------------
  /// r_u, optional control-effort weight [1/V], > 0 when set: appends z3 = r_u·u(t − τ), so
  /// n_z = 3 and D = [0; 0; r_u] (math.md §2.1, §2.5). Unset (default): n_z = 2, D = 0.
  std::optional<double> r_u;

  // ---- Numerical scaling, §3.5 ------------------------------------------------------------------
  /// Diagonal of S in x = S·x̃ [m, m/s, m/s², m], each > 0. [R] diag(0.04, 0.4, 1, 1).
  std::array<double, 4> state_scaling = {0.04, 0.4, 1.0, 1.0};
  /// Diagonal of W in w = W·w̃ [m/s², N], each > 0. [R] diag(1 m/s², 10 N).
  std::array<double, 2> disturbance_scaling = {1.0, 10.0};
};

/// u_max = F_max / k̄_u [V], the command bound that enforces (5) (math.md §1.4). [V] 9.26 V.
inline double UMax(const DesignSpec& spec) { return spec.F_max_N / spec.k_u_envelope_N_per_V; }

/// Number of controlled outputs n_z: 2, or 3 with the effort row r_u.
inline int OutputCount(const DesignSpec& spec) { return spec.r_u.has_value() ? 3 : 2; }

/// The default box of §3.5 with the plant-dependent data taken from `plant`: τ̄ (actuator),
/// x_max (end stop), F_max (actuator), m_s (seat frame) and the k_u interval and envelope from the
/// scissor geometry at h0 ∓ x_max. The m_d, k_s, c_s intervals keep the §5 values. Validates
/// `plant` and the result (ConfigError).
DesignSpec DesignSpecFromPlant(const PlantParams& plant);

/// As DesignSpecFromPlant, but with every plant parameter fixed at the plant's nominal value
/// (m_d, k_s, c_s from `plant`, k_u = k_u(h0)): only ρ is uncertain (2 vertices). The envelope
/// k̄_u = k_u(h0 + x_max) and hence u_max are unchanged.
DesignSpec NominalDesignSpec(const PlantParams& plant);

/// Level 1 of the certification (issue 3): `spec`'s weights and scalars with the box reduced to
/// the ρ interval and the k_u range over the stroke, on the plant's nominal m_d, k_s, c_s
/// (4 vertices). Validates `plant` and the result.
DesignSpec RhoRobustBox(const DesignSpec& spec, const PlantParams& plant);

/// Level 2: `spec`'s weights and scalars with the full box of DesignSpecFromPlant(plant): ρ, m_d,
/// k_s, c_s and k_u (32 vertices). Validates `plant` and the result.
DesignSpec FullBox(const DesignSpec& spec, const PlantParams& plant);

/// The shipped default of the isolation-oriented design mode (see DesignController). Weights
/// chosen by a study of the linear and nonlinear closed loop (issue 3, "isolation, not only γ"):
///  - filter variant B with k1 = k2 = 0.02: the acceleration filter's pole moves to
///    k2·ω_c = 1.0 rad/s, so above 0.16 Hz x3 ≈ k1·ω_c·ρ·∫a is the absolute velocity and K3 acts
///    as a skyhook damper whose strength follows ρ(x); the DC gain k1/k2 = 1 is kept (k1 = 1 with
///    k2 = 0.02 gives γ_min ≈ 89). Variant A with this pole loses certifiability as ρ_min → 0.1
///    (its pole −k2ρω_c → 0.1 rad/s): Theorem 1 needs γ ≈ 885 for an isolating gain, against 1.18
///    with variant B;
///  - w_max = 0.01: with the default 0.05 the constraints (33) admit no isolating gain;
///  - the level-1 box (RhoRobustBox): ρ ∈ [0.1, 1] and k_u over the stroke on the nominal plant.
/// Everything else is DesignSpecFromPlant(plant). Validates.
DesignSpec IsolationDesignSpec(const PlantParams& plant);

/// Throws ConfigError naming the first invalid field (e.g. "a_rho", "tau_bar_s",
/// "k_s_N_per_m", "m_d_kg.min", "epsilon_grid[3]") and its value: NaN or infinite values,
/// ω_c or k1..k4 <= 0, a_ρ outside (0, 1] (ρ_min <= 0), b_ρ <= 0, τ̄ < 0, w_max <= 0, an empty
/// ε grid or ε <= 0, x_max, F_max or k̄_u <= 0, an inverted (empty) interval, non-positive
/// masses, stiffness or gain, negative damping, k̄_u below the k_u interval, r_u <= 0 when set,
/// non-positive scaling.
void Validate(const DesignSpec& spec);

}  // namespace activeseat
