#include "plant/linear_design_model.hpp"

#include "plant/scissor.hpp"

namespace activeseat {

LinearDesignModel MakeLinearDesignModel(const PlantParams& params) {
  Validate(params);
  LinearDesignModel d;
  d.m_kg = params.driver_seat.m_d_kg + params.driver_seat.m_s_kg;
  d.k_s_N_per_m = params.suspension.k_s_N_per_m;
  d.c_s_N_s_per_m = params.suspension.c_s_N_s_per_m;
  d.k_u_N_per_V = Scissor(params.scissor).ForceGain(params.scissor.h0_m);
  const double m = d.m_kg, k = d.k_s_N_per_m, c = d.c_s_N_s_per_m;
  d.A << 0.0, 1.0, -k / m, -c / m;
  d.B << 0.0, d.k_u_N_per_V / m;
  d.E << 0.0, 0.0, -1.0, 1.0 / m;
  d.C << 1.0, 0.0, -k / m, -c / m;
  d.D_u << 0.0, d.k_u_N_per_V / m;
  d.D_w << 0.0, 0.0, 0.0, 1.0 / m;
  return d;
}

}  // namespace activeseat
