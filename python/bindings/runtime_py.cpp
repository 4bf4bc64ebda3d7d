// Bindings for the controllers of cpp/runtime (the Controller interface itself, SensorSignals and
// ControlOutput are bound with the simulator in sim_py.cpp, which must be defined first).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "sim/controller.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

// RhoForm and FilterVariant belong to the synthesis design data; bind them here only if the
// synthesis bindings (defined before this file's) have not.
template <class E>
bool NotYetBound() {
  return py::detail::get_type_info(typeid(E)) == nullptr;
}

}  // namespace

void DefineRuntime(py::module_& m) {
  py::class_<PassiveController, Controller, std::shared_ptr<PassiveController>>(
      m, "PassiveController", "Always commands 0 V.")
      .def(py::init<>());

  py::class_<DeformationFeedbackParams> dfp(m, "DeformationFeedbackParams",
                                            "Gains of DeformationFeedbackController.");
  DefKeywordInit(dfp);
  dfp.def_readwrite("k_x_V_per_m", &DeformationFeedbackParams::k_x_V_per_m)
      .def_readwrite("k_xdot_V_s_per_m", &DeformationFeedbackParams::k_xdot_V_s_per_m)
      .def_readwrite("k_skyhook_V_s_per_m", &DeformationFeedbackParams::k_skyhook_V_s_per_m)
      .def_readwrite("rate_filter_hz", &DeformationFeedbackParams::rate_filter_hz)
      .def_readwrite("leak_hz", &DeformationFeedbackParams::leak_hz)
      .def_readwrite("u_max_V", &DeformationFeedbackParams::u_max_V);
  py::class_<DeformationFeedbackController, Controller,
             std::shared_ptr<DeformationFeedbackController>>(
      m, "DeformationFeedbackController",
      "u = sat(k_x·x + k_ẋ·ẋ̂ + k_sky·v̂_s) on measured signals (PD + skyhook). With k_x = k_ẋ = 0 "
      "and k_sky < 0 it is the skyhook baseline.")
      .def(py::init<const DeformationFeedbackParams&>(), py::arg("params"))
      .def_property_readonly("params",
                             [](const DeformationFeedbackController& c) { return c.params(); })
      .def_property_readonly("rate_estimate", &DeformationFeedbackController::rate_estimate);

  if (NotYetBound<RhoForm>())
    py::enum_<RhoForm>(m, "RhoForm", "Form of the deformation weight ρ(x) (math.md §2.3).")
        .value("gaussian", RhoForm::kGaussian)
        .value("rational", RhoForm::kRational);
  if (NotYetBound<FilterVariant>())
    py::enum_<FilterVariant>(m, "FilterVariant", "How ρ enters G1 (math.md §2.2).")
        .value("A", FilterVariant::kA)
        .value("B", FilterVariant::kB);
  py::enum_<GainSchedule>(m, "GainSchedule",
                          "What schedules K(σ) = σ·K + (1 − σ)·K_stroke (issue 13).")
      .value("constant", GainSchedule::kConstant)
      .value("stopping_point", GainSchedule::kStoppingPoint)
      .value("deformation", GainSchedule::kDeformation);
  m.def("stopping_point", &StoppingPoint, py::arg("x_m"), py::arg("xdot_m_per_s"),
        py::arg("a_p_m_per_s2"), "Predicted stopping point x + ẋ|ẋ|/(2 a_p) [m].");
  m.def("stroke_schedule", &StrokeSchedule, py::arg("s_m"), py::arg("width_m"), py::arg("exponent"),
        "The gain schedule σ = exp(−(|s|/b_σ)^p) ∈ (0, 1].");
  py::enum_<AccelerationSource>(m, "AccelerationSource", "Accelerometer that feeds x3.")
      .value("driver", AccelerationSource::kDriver)
      .value("seat", AccelerationSource::kSeat);

  using Cfg = AdaptiveWeightedConfig;
  py::class_<Cfg> cfg(m, "AdaptiveWeightedConfig",
                      "Configuration of AdaptiveWeightedController (see the C++ header). K is "
                      "assigned as a whole: cfg.K = [K1, K2, K3, K4].");
  DefKeywordInit(cfg);
  DefCopy(cfg);
  cfg.def_readwrite("K", &Cfg::K)
      .def_readwrite("sample_time_s", &Cfg::sample_time_s)
      .def_readwrite("omega_c_rad_per_s", &Cfg::omega_c_rad_per_s)
      .def_readwrite("k1", &Cfg::k1)
      .def_readwrite("k2", &Cfg::k2)
      .def_readwrite("k3", &Cfg::k3)
      .def_readwrite("k4", &Cfg::k4)
      .def_readwrite("filter_variant", &Cfg::filter_variant)
      .def_readwrite("rho_form", &Cfg::rho_form)
      .def_readwrite("a_rho", &Cfg::a_rho)
      .def_readwrite("b_rho_m", &Cfg::b_rho_m)
      .def_readwrite("adaptive_rho", &Cfg::adaptive_rho)
      .def_readwrite("fixed_rho", &Cfg::fixed_rho)
      .def_readwrite("gain_schedule", &Cfg::gain_schedule)
      .def_readwrite("K_stroke", &Cfg::K_stroke)
      .def_readwrite("schedule_width_m", &Cfg::schedule_width_m)
      .def_readwrite("schedule_exponent", &Cfg::schedule_exponent)
      .def_readwrite("stopping_deceleration_m_per_s2", &Cfg::stopping_deceleration_m_per_s2)
      .def_readwrite("rate_filter_hz", &Cfg::rate_filter_hz)
      .def_readwrite("acceleration_source", &Cfg::acceleration_source)
      .def_readwrite("friction_compensation_V", &Cfg::friction_compensation_V)
      .def_readwrite("friction_compensation_velocity_m_per_s",
                     &Cfg::friction_compensation_velocity_m_per_s)
      .def_readwrite("u_max_V", &Cfg::u_max_V)
      .def_readwrite("slew_rate_V_per_s", &Cfg::slew_rate_V_per_s)
      .def_readwrite("enable_ramp_s", &Cfg::enable_ramp_s)
      .def_readwrite("start_enabled", &Cfg::start_enabled);
  m.def("validate_adaptive_weighted_config", py::overload_cast<const Cfg&>(&Validate),
        py::arg("config"), "Raises ValueError naming the first invalid field.");

  using Sig = AdaptiveWeightedSignals;
  py::class_<Sig>(m, "AdaptiveWeightedSignals", "Internal signals of the latest step.")
      .def_readonly("time_s", &Sig::time_s)
      .def_readonly("deformation_m", &Sig::deformation_m)
      .def_readonly("deformation_rate_m_per_s", &Sig::deformation_rate_m_per_s)
      .def_readonly("acceleration_m_per_s2", &Sig::acceleration_m_per_s2)
      .def_readonly("rho", &Sig::rho)
      .def_readonly("schedule_signal_m", &Sig::schedule_signal_m)
      .def_readonly("sigma", &Sig::sigma)
      .def_readonly("x3_m_per_s2", &Sig::x3_m_per_s2)
      .def_readonly("x4_m", &Sig::x4_m)
      .def_readonly("command_unsaturated_V", &Sig::command_unsaturated_V)
      .def_readonly("enable_gain", &Sig::enable_gain)
      .def_readonly("command_V", &Sig::command_V)
      .def_readonly("saturated", &Sig::saturated)
      .def_readonly("slew_limited", &Sig::slew_limited)
      .def_readonly("status", &Sig::status);

  py::class_<AdaptiveWeightedController, Controller, std::shared_ptr<AdaptiveWeightedController>>(
      m, "AdaptiveWeightedController",
      "u = sat(K·[x, ẋ, x3, x4]) of the deformation-weighted H∞ design (math.md §3.7); with "
      "adaptive_rho = False the fixed-weight baseline.")
      .def(py::init<const Cfg&>(), py::arg("config"))
      .def("set_enabled", &AdaptiveWeightedController::SetEnabled, py::arg("enabled"))
      .def_property_readonly("enabled", &AdaptiveWeightedController::enabled)
      .def_property_readonly(
          "signals", [](const AdaptiveWeightedController& c) { return c.signals(); },
          "A copy of the internal signals of the latest step.")
      .def_property_readonly("config",
                             [](const AdaptiveWeightedController& c) { return c.config(); });
}

}  // namespace activeseat::bindings
