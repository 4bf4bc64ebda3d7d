// The 1-DOF linearised design model of eq. (2) (math.md §1.2).
#pragma once

#include <Eigen/Core>

#include "plant/plant_params.hpp"

namespace activeseat {

/// m·ẍ = −k_s·x − c_s·ẋ + k_u·u(t − τ) + d,  d = −m·ẍ_b + f_d,  m = m_d + m_s.
/// State [x, ẋ], control input u [V], disturbance w = [ẍ_b [m/s²], f_d [N]], outputs
/// y = [x [m], a = ẍ_s [m/s²]]: ẋ = A·x + B·u + E·w, y = C·x + D_u·u + D_w·w.
/// k_u is the gain at the equilibrium height, k_u(h0) (eq. 39). The delay is not part of the
/// matrices: it enters the synthesis (Theorems 1–2), not this realisation.
struct LinearDesignModel {
  double m_kg = 0.0;           ///< m = m_d + m_s [kg]
  double k_s_N_per_m = 0.0;    ///< k_s [N/m]
  double c_s_N_s_per_m = 0.0;  ///< c_s [N·s/m]
  double k_u_N_per_V = 0.0;    ///< k_u(h0) [N/V]
  Eigen::Matrix2d A;           ///< state matrix of [x, ẋ]
  Eigen::Vector2d B;           ///< input matrix of u
  Eigen::Matrix2d E;           ///< disturbance matrix of [ẍ_b, f_d]
  Eigen::Matrix2d C;           ///< output matrix of [x, ẍ_s]
  Eigen::Vector2d D_u;         ///< feed-through of u
  Eigen::Matrix2d D_w;         ///< feed-through of [ẍ_b, f_d]
};

/// Builds the design model from plant parameters (uses suspension.k_s and c_s, the identified
/// linear values, not the scissor geometry; math.md §6 item 13). Throws ConfigError if invalid.
LinearDesignModel MakeLinearDesignModel(const PlantParams& params);

}  // namespace activeseat
