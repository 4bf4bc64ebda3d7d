#include "synthesis/design_spec.hpp"

#include <string>

#include "common/config_error.hpp"
#include "plant/scissor.hpp"

namespace activeseat {
namespace {

void RequireInterval(const std::string& field, const Interval& iv, bool allow_zero) {
  RequireFinite(field + ".min", iv.min);
  RequireFinite(field + ".max", iv.max);
  if (iv.min > iv.max)
    throw ConfigError(field, "= [" + FormatValue(iv.min) + ", " + FormatValue(iv.max) +
                                 "] (empty interval: min must be <= max)");
  if (allow_zero)
    RequireNonNegative(field + ".min", iv.min);
  else
    RequirePositive(field + ".min", iv.min);
}

}  // namespace

Interval ForceGainRange(const ScissorParams& scissor, double x_max_m) {
  const Scissor sc(scissor);
  return {sc.ForceGain(scissor.h0_m - x_max_m), sc.ForceGain(scissor.h0_m + x_max_m)};
}

DesignSpec DesignSpecFromPlant(const PlantParams& plant) {
  Validate(plant);
  DesignSpec spec;
  spec.tau_bar_s = plant.actuator.tau_bar_s;
  spec.x_max_m = plant.end_stop.x_max_m;
  spec.F_max_N = plant.actuator.F_max_N;
  spec.m_s_kg = plant.driver_seat.m_s_kg;
  spec.k_u_N_per_V = ForceGainRange(plant.scissor, spec.x_max_m);
  spec.k_u_envelope_N_per_V = spec.k_u_N_per_V.max;
  Validate(spec);
  return spec;
}

DesignSpec NominalDesignSpec(const PlantParams& plant) {
  DesignSpec spec = DesignSpecFromPlant(plant);
  spec.m_d_kg = Interval::Point(plant.driver_seat.m_d_kg);
  spec.k_s_N_per_m = Interval::Point(plant.suspension.k_s_N_per_m);
  spec.c_s_N_s_per_m = Interval::Point(plant.suspension.c_s_N_s_per_m);
  spec.k_u_N_per_V = Interval::Point(Scissor(plant.scissor).ForceGain(plant.scissor.h0_m));
  Validate(spec);
  return spec;
}

DesignSpec RhoRobustBox(const DesignSpec& spec, const PlantParams& plant) {
  const DesignSpec nominal = NominalDesignSpec(plant);
  DesignSpec out = spec;
  out.m_s_kg = nominal.m_s_kg;
  out.m_d_kg = nominal.m_d_kg;
  out.k_s_N_per_m = nominal.k_s_N_per_m;
  out.c_s_N_s_per_m = nominal.c_s_N_s_per_m;
  out.k_u_N_per_V = DesignSpecFromPlant(plant).k_u_N_per_V;
  Validate(out);
  return out;
}

DesignSpec FullBox(const DesignSpec& spec, const PlantParams& plant) {
  const DesignSpec box = DesignSpecFromPlant(plant);
  DesignSpec out = spec;
  out.m_s_kg = box.m_s_kg;
  out.m_d_kg = box.m_d_kg;
  out.k_s_N_per_m = box.k_s_N_per_m;
  out.c_s_N_s_per_m = box.c_s_N_s_per_m;
  out.k_u_N_per_V = box.k_u_N_per_V;
  Validate(out);
  return out;
}

DesignSpec IsolationDesignSpec(const PlantParams& plant) {
  DesignSpec spec = DesignSpecFromPlant(plant);
  spec.filter_variant = FilterVariant::kB;
  spec.k1 = 0.02;
  spec.k2 = 0.02;
  spec.w_max = 0.01;
  return RhoRobustBox(spec, plant);
}

void Validate(const DesignSpec& s) {
  RequirePositive("omega_c_rad_per_s", s.omega_c_rad_per_s);
  RequirePositive("k1", s.k1);
  RequirePositive("k2", s.k2);
  RequirePositive("k3", s.k3);
  RequirePositive("k4", s.k4);
  if (s.filter_variant != FilterVariant::kA && s.filter_variant != FilterVariant::kB)
    throw ConfigError("filter_variant", "unknown value");

  if (!(s.a_rho > 0.0 && s.a_rho <= 1.0))
    throw ConfigError("a_rho", "= " + FormatValue(s.a_rho) +
                                   " (must be in (0, 1]: rho_min = a_rho > 0 is mandatory, "
                                   "math.md §2.3)");
  RequirePositive("b_rho_m", s.b_rho_m);
  if (s.rho_form != RhoForm::kGaussian && s.rho_form != RhoForm::kRational)
    throw ConfigError("rho_form", "unknown value");
  if (s.rho_interval != RhoInterval::kGlobal && s.rho_interval != RhoInterval::kWithinStroke)
    throw ConfigError("rho_interval", "unknown value");

  RequireNonNegative("tau_bar_s", s.tau_bar_s);
  RequirePositive("w_max", s.w_max);
  if (s.epsilon_grid.empty()) throw ConfigError("epsilon_grid", "is empty (needs at least one ε)");
  for (size_t i = 0; i < s.epsilon_grid.size(); ++i)
    RequirePositive("epsilon_grid[" + std::to_string(i) + "]", s.epsilon_grid[i]);

  RequirePositive("x_max_m", s.x_max_m);
  RequirePositive("F_max_N", s.F_max_N);
  RequirePositive("k_u_envelope_N_per_V", s.k_u_envelope_N_per_V);

  RequireNonNegative("m_s_kg", s.m_s_kg);
  RequireInterval("m_d_kg", s.m_d_kg, /*allow_zero=*/false);
  RequireInterval("k_s_N_per_m", s.k_s_N_per_m, /*allow_zero=*/false);
  RequireInterval("c_s_N_s_per_m", s.c_s_N_s_per_m, /*allow_zero=*/true);
  RequireInterval("k_u_N_per_V", s.k_u_N_per_V, /*allow_zero=*/false);
  if (s.k_u_envelope_N_per_V < s.k_u_N_per_V.max)
    throw ConfigError("k_u_envelope_N_per_V",
                      "= " + FormatValue(s.k_u_envelope_N_per_V) +
                          " (must be >= k_u_N_per_V.max = " + FormatValue(s.k_u_N_per_V.max) +
                          ", otherwise |u| <= u_max does not imply |F_a| <= F_max)");

  if (s.r_u.has_value()) RequirePositive("r_u", *s.r_u);
  for (size_t i = 0; i < s.state_scaling.size(); ++i)
    RequirePositive("state_scaling[" + std::to_string(i) + "]", s.state_scaling[i]);
  for (size_t i = 0; i < s.disturbance_scaling.size(); ++i)
    RequirePositive("disturbance_scaling[" + std::to_string(i) + "]", s.disturbance_scaling[i]);
}

}  // namespace activeseat
