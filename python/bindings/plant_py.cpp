// Bindings for cpp/plant: parameters, scissor, Bouc–Wen, the seat plant and the design model.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "plant/bouc_wen.hpp"
#include "plant/linear_design_model.hpp"
#include "plant/plant_params.hpp"
#include "plant/scissor.hpp"
#include "plant/seat_plant.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

void DefinePlant(py::module_& m) {
  py::enum_<ElasticModel>(m, "ElasticModel")
      .value("linear", ElasticModel::kLinear)
      .value("scissor", ElasticModel::kScissor);
  py::enum_<FrictionModel>(m, "FrictionModel")
      .value("off", FrictionModel::kOff)
      .value("smooth", FrictionModel::kSmooth)
      .value("stick_slip", FrictionModel::kStickSlip);
  py::enum_<FrictionMode>(m, "FrictionMode")
      .value("slip_positive", FrictionMode::kSlipPositive)
      .value("slip_negative", FrictionMode::kSlipNegative)
      .value("stick", FrictionMode::kStick);
  py::enum_<ActuatorGainModel>(m, "ActuatorGainModel")
      .value("scissor", ActuatorGainModel::kScissor)
      .value("constant", ActuatorGainModel::kConstant);

  Struct<DriverSeatParams> ds(m, "DriverSeatParams",
                              "Driver and seat-frame masses, cushion (eq. 1).");
  ds.keyword_init();
  ds.field("m_d_kg", &DriverSeatParams::m_d_kg, "m_d, driver mass [kg], > 0.");
  ds.field("m_s_kg", &DriverSeatParams::m_s_kg, "m_s, suspended seat frame and cushion [kg], > 0.");
  ds.field("k_d_N_per_m", &DriverSeatParams::k_d_N_per_m,
           "k_d, cushion/body stiffness [N/m], > 0.");
  ds.field("c_d_N_s_per_m", &DriverSeatParams::c_d_N_s_per_m,
           "c_d, cushion/body damping [N·s/m], >= 0.");
  ds.field("rigid_driver", &DriverSeatParams::rigid_driver,
           "If true the driver is rigidly attached to the seat frame (x_d = x_s): the plant "
           "collapses to the 1-DOF model of eq. (2) with m = m_d + m_s, and k_d, c_d are ignored.");

  Struct<SuspensionParams> su(m, "SuspensionParams", "Suspension spring and viscous damping.");
  su.keyword_init();
  su.field("k_s_N_per_m", &SuspensionParams::k_s_N_per_m,
           "k_s, linearised suspension stiffness [N/m], > 0.");
  su.field("c_s_N_s_per_m", &SuspensionParams::c_s_N_s_per_m,
           "c_s, design (linearised) damping [N·s/m], >= 0, used by the 1-DOF design model (eq. 2) "
           "only.");
  su.field("c_viscous_N_s_per_m", &SuspensionParams::c_viscous_N_s_per_m,
           "Extra viscous damper acting in parallel [N·s/m], >= 0.");
  su.field("elastic_model", &SuspensionParams::elastic_model, "see ElasticModel.");

  Struct<ScissorParams> sc(m, "ScissorParams", "Scissor geometry, gear and servo (eqs. 36–41).");
  sc.keyword_init();
  sc.field("arm_length_m", &ScissorParams::arm_length_m,
           "L, scissor arm length [m], > h0 + x_max.");
  sc.field("h0_m", &ScissorParams::h0_m, "h0, pivot-to-pivot height at equilibrium [m], > 0.");
  sc.field("gear_ratio", &ScissorParams::gear_ratio, "i, motor reduction ratio [-], > 0.");
  sc.field("k_T_N_m_per_V", &ScissorParams::k_T_N_m_per_V, "k_T, servo torque gain [N·m/V], > 0.");
  sc.field("k_h_N_per_m", &ScissorParams::k_h_N_per_m, "k_h, horizontal spring rate [N/m], > 0.");
  sc.field("preload_N", &ScissorParams::preload_N,
           "F_sp0, horizontal-spring preload at h0 [N], >= 0.");
  sc.field("motor_at_centre_pivot", &ScissorParams::motor_at_centre_pivot,
           "Motor at the centre (crossing) pivot: factor 2 in eq. (36) [T]");

  Struct<FrictionParams> fr(m, "FrictionParams", "Coulomb friction (eq. 42).");
  fr.keyword_init();
  fr.field("model", &FrictionParams::model, "how friction is represented");
  fr.field("f_c_N", &FrictionParams::f_c_N, "f_c, Coulomb (kinetic) friction force [N], >= 0.");
  fr.field("v_eps_m_per_s", &FrictionParams::v_eps_m_per_s,
           "v_ε, tanh smoothing velocity [m/s], > 0.");
  fr.field("static_ratio", &FrictionParams::static_ratio,
           "Static-to-kinetic ratio f_s/f_c for kStickSlip [-], >= 1.");

  Struct<BoucWenParams> bw(m, "BoucWenParams", "Extended Bouc–Wen gear damping (eq. 43).");
  bw.keyword_init();
  bw.field("enabled", &BoucWenParams::enabled, "false removes the whole element (c_h and α·z).");
  bw.field("c_h_N_s_per_m", &BoucWenParams::c_h_N_s_per_m,
           "c_h, viscous (non-hysteretic) coefficient [N·s/m], >= 0.");
  bw.field("alpha_N_per_m", &BoucWenParams::alpha_N_per_m,
           "α, hysteretic coefficient [N/m], >= 0.");
  bw.field("A", &BoucWenParams::A, "A_bw [-], > 0.");
  bw.field("beta_per_m", &BoucWenParams::beta_per_m, "β_bw [m^-n].");
  bw.field("gamma_per_m", &BoucWenParams::gamma_per_m, "γ_bw [m^-n]; β+γ > 0 required.");
  bw.field("n", &BoucWenParams::n, "n, loop-shape exponent [-], >= 1.");

  Struct<EndStopParams> es(m, "EndStopParams", "End-stop bumps beyond ±(x_max + clearance).");
  es.keyword_init();
  es.field("x_max_m", &EndStopParams::x_max_m, "x_max, stroke limit of constraint (4) [m], > 0.");
  es.field("clearance_m", &EndStopParams::clearance_m,
           "free travel beyond x_max before contact [m], >= 0.");
  es.field("k_stop_N_per_m", &EndStopParams::k_stop_N_per_m, "contact stiffness [N/m], >= 0.");
  es.field("c_stop_N_s_per_m", &EndStopParams::c_stop_N_s_per_m,
           "contact damping at full engagement [N·s/m], >= 0.");
  es.field("damping_ramp_m", &EndStopParams::damping_ramp_m,
           "δ_r, penetration over which damping fades in [m], > 0.");

  Struct<ActuatorParams> ac(m, "ActuatorParams",
                            "Command → delay → low-pass → k_u(h) → saturation (eqs. 3, 5).");
  ac.keyword_init();
  ac.field("enabled", &ActuatorParams::enabled,
           "false: no actuator (passive seat), commands ignored.");
  ac.field("F_max_N", &ActuatorParams::F_max_N,
           "F_max, force capacity of constraint (5) [N], > 0.");
  ac.field("tau_bar_s", &ActuatorParams::tau_bar_s, "τ̄, loop-delay bound [s], >= 0.");
  ac.field("lowpass_hz", &ActuatorParams::lowpass_hz,
           "f_lp, cut-off of the first-order low-pass between command and force [Hz], > 0");
  ac.field("gain_model", &ActuatorParams::gain_model, "how k_u depends on the height");

  Struct<PlantParams> pp(m, "PlantParams", "The complete plant parameter set (SI units).");
  pp.keyword_init();
  pp.field("name", &PlantParams::name, "name of the parameter set");
  pp.field("g_m_per_s2", &PlantParams::g_m_per_s2,
           "gravity [m/s²]; enters only through the preload.");
  pp.field("driver_seat", &PlantParams::driver_seat, "driver and seat-frame masses, cushion");
  pp.field("suspension", &PlantParams::suspension, "suspension spring and viscous damping");
  pp.field("scissor", &PlantParams::scissor, "scissor geometry, gear and servo");
  pp.field("friction", &PlantParams::friction, "Coulomb friction");
  pp.field("bouc_wen", &PlantParams::bouc_wen, "Bouc–Wen gear damping");
  pp.field("end_stop", &PlantParams::end_stop, "end-stop bumps");
  pp.field("actuator", &PlantParams::actuator, "command → delay → low-pass → k_u(h) → saturation");
  pp.def("to_toml", &PlantParamsToToml, "TOML text that parse_plant_params reads back.");
  pp.repr([](const PlantParams& p) { return "<PlantParams '" + p.name + "'>"; });

  m.def("validate_plant_params", py::overload_cast<const PlantParams&>(&Validate),
        py::arg("params"), "Raises ValueError naming the first invalid field.");
  m.def("load_plant_params", &LoadPlantParams, py::arg("path"),
        "Load a params TOML file (values may be {value, unit, source} tables).");
  m.def("parse_plant_params", &ParsePlantParams, py::arg("toml_text"),
        py::arg("origin") = "<string>", "Parse params from TOML text.");
  m.def("plant_params_to_toml", &PlantParamsToToml, py::arg("params"));
  m.def("passive_damper_baseline", &PassiveDamperBaseline, py::arg("active"),
        py::arg("c_N_s_per_m") = 600.0,
        "The paper's passive baseline: actuator and gear replaced by a viscous damper.");
  m.def("bouc_wen_bound", &BoucWenBound, py::arg("params"),
        "z̄ = (A/(β+γ))^(1/n), eq. (45); inf when the sufficient condition fails.");

  py::class_<Scissor>(m, "Scissor", "Scissor kinematics and statics (eqs. 36–41).")
      .def(py::init<const ScissorParams&>(), py::arg("params"))
      .def("span", &Scissor::Span, py::arg("h_m"))
      .def("force_gain", &Scissor::ForceGain, py::arg("h_m"), "k_u(h) [N/V], eq. (39)")
      .def("force_from_torque", &Scissor::ForceFromTorque, py::arg("h_m"), py::arg("torque_N_m"))
      .def("spring_force", &Scissor::SpringForce, py::arg("h_m"))
      .def("upward_force", &Scissor::UpwardForce, py::arg("h_m"))
      .def("restoring_force", &Scissor::RestoringForce, py::arg("h_m"), "F_k(h), eq. (40)")
      .def("equivalent_stiffness", &Scissor::EquivalentStiffness, py::arg("h_m"),
           "k_eq(h), eq. (41)");

  py::class_<SeatPlant>(m, "SeatPlant", "The nonlinear 2-DOF plant (validated, immutable).")
      .def(py::init<const PlantParams&>(), py::arg("params"))
      .def_property_readonly("params", &SeatPlant::params)
      .def_property_readonly("scissor", &SeatPlant::scissor,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("total_mass_kg", &SeatPlant::total_mass_kg)
      .def_property_readonly("contact_deformation_m", &SeatPlant::contact_deformation_m)
      .def("elastic_force", &SeatPlant::ElasticForce, py::arg("x_m"))
      .def("end_stop_force", &SeatPlant::EndStopForce, py::arg("x_m"), py::arg("xdot_m_per_s"))
      .def("force_gain", &SeatPlant::ForceGain, py::arg("x_m"));

  Struct<LinearDesignModel>(m, "LinearDesignModel",
                            "1-DOF design model of eq. (2): states [x, ẋ], input u, "
                            "disturbances [ẍ_b, f_d], outputs [x, ẍ_s].")
      .readonly("m_kg", &LinearDesignModel::m_kg, "m = m_d + m_s [kg]")
      .readonly("k_s_N_per_m", &LinearDesignModel::k_s_N_per_m, "k_s [N/m]")
      .readonly("c_s_N_s_per_m", &LinearDesignModel::c_s_N_s_per_m, "c_s [N·s/m]")
      .readonly("k_u_N_per_V", &LinearDesignModel::k_u_N_per_V, "k_u(h0) [N/V]")
      .readonly("A", &LinearDesignModel::A, "state matrix of [x, ẋ]")
      .readonly("B", &LinearDesignModel::B, "input matrix of u")
      .readonly("E", &LinearDesignModel::E, "disturbance matrix of [ẍ_b, f_d]")
      .readonly("C", &LinearDesignModel::C, "output matrix of [x, ẍ_s]")
      .readonly("D_u", &LinearDesignModel::D_u, "feed-through of u")
      .readonly("D_w", &LinearDesignModel::D_w, "feed-through of [ẍ_b, f_d]");
  m.def("make_linear_design_model", &MakeLinearDesignModel, py::arg("params"));
}

}  // namespace activeseat::bindings
