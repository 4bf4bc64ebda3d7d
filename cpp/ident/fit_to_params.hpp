// Write-back of an identification result into a plant parameter set (then PlantParamsToToml).
#pragma once

#include "ident/fit_result.hpp"
#include "plant/plant_params.hpp"

namespace activeseat {

/// Returns `base` with the identified values of `result` (status kConverged) written in:
/// - "component": f_c_N, v_eps_m_per_s → friction (model kSmooth if it was kOff);
///   c_h_N_s_per_m, alpha_N_per_m, A, beta_per_m, gamma_per_m, n → bouc_wen (enabled);
///   c_s_N_s_per_m = c_h + c_viscous (the design damping, eq. 46). k0 and f0 are not written.
/// - "plant_1dof": m_kg → m_d = m − m_s (m_s kept; rigid_driver set); k_N_per_m → k_s with the
///   linear elastic model; c_N_s_per_m → c_h = c − c_viscous and c_s = c; f_c_N, v_eps_m_per_s,
///   alpha_N_per_m, A, beta_per_m, gamma_per_m, n as above; k_u_N_per_V → k_T through eq. (39)
///   at h0, with the constant gain model.
/// - "plant_2dof": m_s_kg, m_d_kg, k_d_N_per_m, c_d_N_s_per_m → driver_seat (rigid_driver
///   false); the other parameters as for "plant_1dof".
/// `name` (if non-empty) replaces params.name. The result is validated. Throws ConfigError if the
/// status is not kConverged, the model is unknown, or a value does not fit (e.g. m <= m_s).
PlantParams ApplyFitToPlantParams(const FitResult& result, const PlantParams& base,
                                  const std::string& name = "");

}  // namespace activeseat
