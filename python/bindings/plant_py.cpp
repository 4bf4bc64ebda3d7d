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

#define AS_FIELD(cls, T, f) cls.def_readwrite(#f, &T::f)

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

  py::class_<DriverSeatParams> ds(m, "DriverSeatParams",
                                  "Driver and seat-frame masses, cushion (eq. 1).");
  DefKeywordInit(ds);
  AS_FIELD(ds, DriverSeatParams, m_d_kg);
  AS_FIELD(ds, DriverSeatParams, m_s_kg);
  AS_FIELD(ds, DriverSeatParams, k_d_N_per_m);
  AS_FIELD(ds, DriverSeatParams, c_d_N_s_per_m);
  AS_FIELD(ds, DriverSeatParams, rigid_driver);

  py::class_<SuspensionParams> su(m, "SuspensionParams", "Suspension spring and viscous damping.");
  DefKeywordInit(su);
  AS_FIELD(su, SuspensionParams, k_s_N_per_m);
  AS_FIELD(su, SuspensionParams, c_s_N_s_per_m);
  AS_FIELD(su, SuspensionParams, c_viscous_N_s_per_m);
  AS_FIELD(su, SuspensionParams, elastic_model);

  py::class_<ScissorParams> sc(m, "ScissorParams",
                               "Scissor geometry, gear and servo (eqs. 36–41).");
  DefKeywordInit(sc);
  AS_FIELD(sc, ScissorParams, arm_length_m);
  AS_FIELD(sc, ScissorParams, h0_m);
  AS_FIELD(sc, ScissorParams, gear_ratio);
  AS_FIELD(sc, ScissorParams, k_T_N_m_per_V);
  AS_FIELD(sc, ScissorParams, k_h_N_per_m);
  AS_FIELD(sc, ScissorParams, preload_N);
  AS_FIELD(sc, ScissorParams, motor_at_centre_pivot);

  py::class_<FrictionParams> fr(m, "FrictionParams", "Coulomb friction (eq. 42).");
  DefKeywordInit(fr);
  AS_FIELD(fr, FrictionParams, model);
  AS_FIELD(fr, FrictionParams, f_c_N);
  AS_FIELD(fr, FrictionParams, v_eps_m_per_s);
  AS_FIELD(fr, FrictionParams, static_ratio);

  py::class_<BoucWenParams> bw(m, "BoucWenParams", "Extended Bouc–Wen gear damping (eq. 43).");
  DefKeywordInit(bw);
  AS_FIELD(bw, BoucWenParams, enabled);
  AS_FIELD(bw, BoucWenParams, c_h_N_s_per_m);
  AS_FIELD(bw, BoucWenParams, alpha_N_per_m);
  AS_FIELD(bw, BoucWenParams, A);
  AS_FIELD(bw, BoucWenParams, beta_per_m);
  AS_FIELD(bw, BoucWenParams, gamma_per_m);
  AS_FIELD(bw, BoucWenParams, n);

  py::class_<EndStopParams> es(m, "EndStopParams", "End-stop bumps beyond ±(x_max + clearance).");
  DefKeywordInit(es);
  AS_FIELD(es, EndStopParams, x_max_m);
  AS_FIELD(es, EndStopParams, clearance_m);
  AS_FIELD(es, EndStopParams, k_stop_N_per_m);
  AS_FIELD(es, EndStopParams, c_stop_N_s_per_m);
  AS_FIELD(es, EndStopParams, damping_ramp_m);

  py::class_<ActuatorParams> ac(m, "ActuatorParams",
                                "Command → delay → low-pass → k_u(h) → saturation (eqs. 3, 5).");
  DefKeywordInit(ac);
  AS_FIELD(ac, ActuatorParams, enabled);
  AS_FIELD(ac, ActuatorParams, F_max_N);
  AS_FIELD(ac, ActuatorParams, tau_bar_s);
  AS_FIELD(ac, ActuatorParams, lowpass_hz);
  AS_FIELD(ac, ActuatorParams, gain_model);

  py::class_<PlantParams> pp(m, "PlantParams", "The complete plant parameter set (SI units).");
  DefKeywordInit(pp);
  AS_FIELD(pp, PlantParams, name);
  AS_FIELD(pp, PlantParams, g_m_per_s2);
  AS_FIELD(pp, PlantParams, driver_seat);
  AS_FIELD(pp, PlantParams, suspension);
  AS_FIELD(pp, PlantParams, scissor);
  AS_FIELD(pp, PlantParams, friction);
  AS_FIELD(pp, PlantParams, bouc_wen);
  AS_FIELD(pp, PlantParams, end_stop);
  AS_FIELD(pp, PlantParams, actuator);
  pp.def("to_toml", &PlantParamsToToml, "TOML text that parse_plant_params reads back.");
  pp.def("__repr__", [](const PlantParams& p) { return "<PlantParams '" + p.name + "'>"; });
  DefCopy(pp);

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

  py::class_<LinearDesignModel>(m, "LinearDesignModel",
                                "1-DOF design model of eq. (2): states [x, ẋ], input u, "
                                "disturbances [ẍ_b, f_d], outputs [x, ẍ_s].")
      .def_readonly("m_kg", &LinearDesignModel::m_kg)
      .def_readonly("k_s_N_per_m", &LinearDesignModel::k_s_N_per_m)
      .def_readonly("c_s_N_s_per_m", &LinearDesignModel::c_s_N_s_per_m)
      .def_readonly("k_u_N_per_V", &LinearDesignModel::k_u_N_per_V)
      .def_readonly("A", &LinearDesignModel::A)
      .def_readonly("B", &LinearDesignModel::B)
      .def_readonly("E", &LinearDesignModel::E)
      .def_readonly("C", &LinearDesignModel::C)
      .def_readonly("D_u", &LinearDesignModel::D_u)
      .def_readonly("D_w", &LinearDesignModel::D_w);
  m.def("make_linear_design_model", &MakeLinearDesignModel, py::arg("params"));
}

#undef AS_FIELD

}  // namespace activeseat::bindings
