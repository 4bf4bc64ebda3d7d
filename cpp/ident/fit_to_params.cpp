#include "ident/fit_to_params.hpp"

#include <cmath>

#include "common/config_error.hpp"
#include "plant/scissor.hpp"

namespace activeseat {

namespace {
void ApplyDissipation(const FitResult& r, PlantParams* p) {
  p->friction.f_c_N = r.Value("f_c_N");
  p->friction.v_eps_m_per_s = r.Value("v_eps_m_per_s");
  if (p->friction.model == FrictionModel::kOff) p->friction.model = FrictionModel::kSmooth;
  auto& bw = p->bouc_wen;
  bw.enabled = true;
  bw.alpha_N_per_m = r.Value("alpha_N_per_m");
  bw.A = r.Value("A");
  bw.beta_per_m = r.Value("beta_per_m");
  bw.gamma_per_m = r.Value("gamma_per_m");
  bw.n = r.Value("n");
}

// k → k_s (linear elastic model), c → c_h = c − c_viscous and c_s = c, k_u → k_T by eq. (39).
void ApplySuspensionAndGain(const FitResult& r, PlantParams* pp) {
  PlantParams& p = *pp;
  p.suspension.k_s_N_per_m = r.Value("k_N_per_m");
  p.suspension.elastic_model = ElasticModel::kLinear;
  const double c = r.Value("c_N_s_per_m");
  const double c_h = c - p.suspension.c_viscous_N_s_per_m;
  if (c_h < 0.0)
    throw ConfigError("result.c_N_s_per_m",
                      "= " + FormatValue(c) + " (below the base's c_viscous = " +
                          FormatValue(p.suspension.c_viscous_N_s_per_m) + ")");
  p.bouc_wen.c_h_N_s_per_m = c_h;
  p.suspension.c_s_N_s_per_m = c;
  // k_u(h0) of eq. (39) is linear in k_T: the k_T that gives the fitted k_u is k_u over the gain
  // of the same scissor with k_T = 1 N·m/V.
  ScissorParams unit = p.scissor;
  unit.k_T_N_m_per_V = 1.0;
  p.scissor.k_T_N_m_per_V = r.Value("k_u_N_per_V") / Scissor(unit).ForceGain(unit.h0_m);
  p.actuator.gain_model = ActuatorGainModel::kConstant;
}

}  // namespace

PlantParams ApplyFitToPlantParams(const FitResult& r, const PlantParams& base,
                                  const std::string& name) {
  if (r.status != FitStatus::kConverged)
    throw ConfigError("result.status", std::string("= ") + FitStatusName(r.status) +
                                           " (only a converged fit can be written back)");
  PlantParams p = base;
  if (!name.empty()) p.name = name;
  if (r.model == "component") {
    ApplyDissipation(r, &p);
    p.bouc_wen.c_h_N_s_per_m = r.Value("c_h_N_s_per_m");
    p.suspension.c_s_N_s_per_m = p.bouc_wen.c_h_N_s_per_m + p.suspension.c_viscous_N_s_per_m;
  } else if (r.model == "plant_1dof") {
    ApplyDissipation(r, &p);
    const double m = r.Value("m_kg");
    if (!(m > p.driver_seat.m_s_kg))
      throw ConfigError("result.m_kg", "= " + FormatValue(m) + " (must exceed m_s = " +
                                           FormatValue(p.driver_seat.m_s_kg) + ")");
    p.driver_seat.m_d_kg = m - p.driver_seat.m_s_kg;
    p.driver_seat.rigid_driver = true;
    ApplySuspensionAndGain(r, &p);
  } else if (r.model == "plant_2dof") {
    ApplyDissipation(r, &p);
    p.driver_seat.m_s_kg = r.Value("m_s_kg");
    p.driver_seat.m_d_kg = r.Value("m_d_kg");
    p.driver_seat.k_d_N_per_m = r.Value("k_d_N_per_m");
    p.driver_seat.c_d_N_s_per_m = r.Value("c_d_N_s_per_m");
    p.driver_seat.rigid_driver = false;
    ApplySuspensionAndGain(r, &p);
  } else {
    throw ConfigError("result.model", "= '" + r.model + "' (unknown model)");
  }
  Validate(p);
  return p;
}

}  // namespace activeseat
