// Augmented system of the deformation-weighted H∞ design (math.md §2.3–2.6, §3.5): the plant of
// eq. (2) with the virtual filter states of eq. (9), its affine split in ρ, the vertex set of the
// parameter box and the numerical scaling.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "synthesis/design_spec.hpp"

namespace activeseat {

inline constexpr int kAugmentedStateDim = 4;  ///< n: x = [x, ẋ, x3, x4].
inline constexpr int kDisturbanceDim = 2;     ///< n_w: w = [ẍ_b [m/s²], f_d [N]].
inline constexpr int kInputDim = 1;           ///< n_u: u [V].

/// ρ(x) (Rho of runtime/deformation_weight.hpp) with the weight parameters of `spec`. RT-safe.
inline double Rho(double x_m, const DesignSpec& spec) noexcept {
  return Rho(x_m, spec.a_rho, spec.b_rho_m, spec.rho_form);
}

/// The LMI interval [ρ_min, ρ_max] (math.md §2.3): [a_ρ, 1] for RhoInterval::kGlobal,
/// [ρ(x_max), 1] for RhoInterval::kWithinStroke. Validates `spec`.
Interval RhoBounds(const DesignSpec& spec);

/// One point θ = (ρ, m, k_s, c_s, k_u) of the parameter box (math.md §3.5).
struct ParameterPoint {
  double rho = 1.0;              ///< ρ [-], >= 0 (0 gives the ρ-free part A0, B0, E0).
  double m_kg = 80.0;            ///< m = m_d + m_s, integrated mass [kg], > 0.
  double k_s_N_per_m = 4500.0;   ///< k_s [N/m], > 0.
  double c_s_N_s_per_m = 426.0;  ///< c_s [N·s/m], >= 0.
  double k_u_N_per_V = 40.99;    ///< k_u [N/V], > 0.
};

/// ẋ = A x + B u(t − τ) + E w,  z = C x + D u(t − τ) + F w  (eqs. 10–11), with the constraint
/// output x_1 = C_x x of (4). Sizes n = 4, n_w = 2, n_z = OutputCount(spec) (2 or 3).
struct AugmentedSystem {
  Eigen::Matrix4d A;              ///< state matrix (n × n)
  Eigen::Vector4d B;              ///< delayed-input matrix (n × 1)
  Eigen::Matrix<double, 4, 2> E;  ///< disturbance matrix (n × n_w)
  Eigen::MatrixXd C;              ///< n_z × n: rows e3ᵀ, e4ᵀ (and 0 for the effort row).
  Eigen::VectorXd D;              ///< n_z × 1: 0, or [0; 0; r_u].
  Eigen::MatrixXd F;              ///< n_z × n_w: w → z feed-through, 0 for this cost.
  Eigen::RowVector4d C_x;         ///< Stroke output of (4)/(33): [1 0 0 0] (scaled: C_x S).
};

/// The affine split of eq. (12): A(ρ) = A0 + ρ A1, B(ρ) = B0 + ρ B1, E(ρ) = E0 + ρ E1, at fixed
/// (m, k_s, c_s, k_u). Only row 3 depends on ρ (rank-one corrections), with c1 = k1·ω_c:
///   A1 = e3·[−c1 k_s/m, −c1 c_s/m, −k2 ω_c, 0]  (variant B: third entry 0),
///   B1 = e3·c1 k_u/m,   E1 = e3·[0, c1/m].
struct AffineSplit {
  Eigen::Matrix4d A0, A1;
  Eigen::Vector4d B0, B1;
  Eigen::Matrix<double, 4, 2> E0, E1;
  Eigen::MatrixXd C;  ///< ρ-independent, as in AugmentedSystem.
  Eigen::VectorXd D;
  Eigen::MatrixXd F;
  Eigen::RowVector4d C_x;
};

/// Eqs. (10)–(11) at θ, with c1 = k1·ω_c:
///   A(ρ) = [ 0            1             0            0
///            −k_s/m       −c_s/m        0            0
///            −ρ c1 k_s/m  −ρ c1 c_s/m   −ρ k2 ω_c    0         (variant B: −k2 ω_c)
///            k3 ω_c       0             0            −k4 ω_c ]
///   B(ρ) = [0; k_u/m; ρ c1 k_u/m; 0],   E(ρ) = [0 0; −1 1/m; 0 ρ c1/m; 0 0],
///   C = [e3ᵀ; e4ᵀ] (+ a zero row), D = 0 (or [0; 0; r_u]), F = 0, C_x = e1ᵀ.
/// Throws ConfigError for an invalid spec or point (fields "point.rho", "point.m_kg", ...).
AugmentedSystem MakeAugmentedSystem(const DesignSpec& spec, const ParameterPoint& point);

/// The split of eq. (12) at the plant values of `point` (its ρ is ignored). Throws ConfigError.
AffineSplit MakeAffineSplit(const DesignSpec& spec, const ParameterPoint& point);

/// S = diag(state_scaling), x = S x̃ (math.md §3.5).
Eigen::Matrix4d StateScaling(const DesignSpec& spec);
/// W = diag(disturbance_scaling), w = W w̃ (math.md §3.5).
Eigen::Matrix2d DisturbanceScaling(const DesignSpec& spec);

/// The scaled system of math.md §3.5: Ã = S⁻¹AS, B̃ = S⁻¹B, Ẽ = S⁻¹EW, C̃ = CS, D̃ = D, F̃ = FW,
/// C̃_x = C_x S (u and z are not scaled). The transfer function w̃ → z equals that of w → z times W.
AugmentedSystem ScaleSystem(const AugmentedSystem& sys, const DesignSpec& spec);

/// K = K̃ S⁻¹: the physical gain (u = K x) from a gain designed on the scaled system (u = K̃ x̃).
Eigen::RowVector4d UnscaleGain(const Eigen::RowVector4d& K_scaled, const DesignSpec& spec);
/// K̃ = K S, the inverse of UnscaleGain.
Eigen::RowVector4d ScaleGain(const Eigen::RowVector4d& K, const DesignSpec& spec);

/// One vertex of the parameter box with its matrices, unscaled and scaled.
struct Vertex {
  ParameterPoint point;    ///< ρ, m = m_d + m_s, k_s, c_s, k_u at this vertex.
  double m_d_kg = 0.0;     ///< the driver mass of this vertex (m − m_s) [kg].
  AugmentedSystem system;  ///< A, B, E, C, D, F, C_x.
  AugmentedSystem scaled;  ///< Ã, B̃, Ẽ, C̃, D, F̃, C̃_x (ScaleSystem).
};

/// The vertices of the box ρ ∈ {ρ_min, ρ_max} × m_d × k_s × c_s × k_u (math.md §3.5): 2⁵ = 32 for a
/// full box, one value per degenerate interval (e.g. 2 for the nominal, ρ-only design, 1 if the
/// ρ interval is degenerate too), duplicates removed. Order: ρ varies slowest, then m_d, k_s, c_s,
/// and k_u fastest; min before max. Every entry of A, B, E is multi-affine in (ρ, 1/m, k_s, c_s,
/// k_u), so Φ̄ < 0 at these vertices implies Φ̄ < 0 on the whole box. Validates `spec`.
std::vector<Vertex> EnumerateVertices(const DesignSpec& spec);

}  // namespace activeseat
