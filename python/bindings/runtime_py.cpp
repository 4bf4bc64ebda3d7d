// Bindings for the controllers of cpp/runtime and the deformation-weight enums (RhoForm,
// FilterVariant, GainSchedule). Controller, SensorSignals and ControlOutput come from sim_py.cpp.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "sim/controller.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

void DefineRuntime(py::module_& m) {
  py::class_<PassiveController, Controller, std::shared_ptr<PassiveController>>(
      m, "PassiveController", "Always commands 0 V.")
      .def(py::init<>());

  Struct<DeformationFeedbackParams> dfp(m, "DeformationFeedbackParams",
                                        "Gains of DeformationFeedbackController.");
  dfp.keyword_init();
  dfp.field("k_x_V_per_m", &DeformationFeedbackParams::k_x_V_per_m,
            "gain on deformation x = x_s − x_b [V/m]")
      .field("k_xdot_V_s_per_m", &DeformationFeedbackParams::k_xdot_V_s_per_m,
             "gain on the filtered deformation rate [V·s/m]")
      .field("k_skyhook_V_s_per_m", &DeformationFeedbackParams::k_skyhook_V_s_per_m,
             "gain on the absolute seat velocity estimate [V·s/m]")
      .field("rate_filter_hz", &DeformationFeedbackParams::rate_filter_hz,
             "Cut-off f_f of the band-limited differentiator ω_f·s/(s + ω_f) (Tustin) that "
             "estimates the deformation rate [Hz], > 0: the rig has no velocity sensor (see "
             "BandLimitedDifferentiator).")
      .field("leak_hz", &DeformationFeedbackParams::leak_hz,
             "Corner of the leaky integrator that turns seat acceleration into absolute velocity "
             "[Hz] > 0 (a high-pass at this frequency removes the integrator drift).")
      .field("u_max_V", &DeformationFeedbackParams::u_max_V,
             "command saturation |u| <= u_max [V], > 0");
  py::class_<DeformationFeedbackController, Controller,
             std::shared_ptr<DeformationFeedbackController>>(
      m, "DeformationFeedbackController",
      "u = sat(k_x·x + k_ẋ·ẋ̂ + k_sky·v̂_s) on measured signals (PD + skyhook). With k_x = k_ẋ = 0 "
      "and k_sky < 0 it is the skyhook baseline.")
      .def(py::init<const DeformationFeedbackParams&>(), py::arg("params"))
      .def_property_readonly("params",
                             [](const DeformationFeedbackController& c) { return c.params(); })
      .def_property_readonly("rate_estimate", &DeformationFeedbackController::rate_estimate);

  // RhoForm, FilterVariant and GainSchedule (runtime/deformation_weight.hpp) are runtime types; the
  // synthesis bindings (defined after this file's) use them.
  py::enum_<RhoForm>(m, "RhoForm", "Form of the deformation weight ρ(x) (math.md §2.3).")
      .value("gaussian", RhoForm::kGaussian)
      .value("rational", RhoForm::kRational);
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
  Struct<Cfg> cfg(m, "AdaptiveWeightedConfig",
                  "Configuration of AdaptiveWeightedController (see the C++ header). K is "
                  "assigned as a whole: cfg.K = [K1, K2, K3, K4].");
  cfg.keyword_init();
  cfg.field("K", &Cfg::K,
            "K = [K1, K2, K3, K4] of u = K·[x, ẋ, x3, x4] (math.md §2.5), physical units [V/m, "
            "V·s/m, V·s²/m, V/m] (x3 = G1·a is an acceleration, x4 = G2·x a displacement), finite.")
      .field("sample_time_s", &Cfg::sample_time_s,
             "T_s, the sample period the controller is discretised for [s], finite and > 0.")
      .field("omega_c_rad_per_s", &Cfg::omega_c_rad_per_s, "ω_c [rad/s], > 0.")
      .field("k1", &Cfg::k1, "k1, G1 gain factor [-], > 0.")
      .field("k2", &Cfg::k2, "k2, G1 pole factor [-], > 0.")
      .field("k3", &Cfg::k3, "k3, G2 gain factor [-], > 0.")
      .field("k4", &Cfg::k4, "k4, G2 pole factor [-], > 0.")
      .field("filter_variant", &Cfg::filter_variant,
             "kA: ẋ3 = −k2ρω_c·x3 + k1ρω_c·a (eq. 9); kB: ẋ3 = −k2ω_c·x3 + k1ω_c·ρ·a.")
      .field("rho_form", &Cfg::rho_form, "form of ρ(x).")
      .field("a_rho", &Cfg::a_rho, "a_ρ, lower bound of ρ [-], in (0, 1].")
      .field("b_rho_m", &Cfg::b_rho_m, "b_ρ, deformation scale of ρ [m], > 0.")
      .field("adaptive_rho", &Cfg::adaptive_rho,
             "true: ρ = ρ(x_k) each sample (the adaptive design).")
      .field("fixed_rho", &Cfg::fixed_rho,
             "The constant ρ used when adaptive_rho is false [-], finite and > 0.")
      .field("gain_schedule", &Cfg::gain_schedule, "What schedules the gain.")
      .field("K_stroke", &Cfg::K_stroke,
             "K_stroke, the gain at σ = 0 (stroke keeping: relative stiffness and damping that let "
             "the seat follow the platform's slow motion) [V/m, V·s/m, V·s²/m, V/m], finite.")
      .field("schedule_width_m", &Cfg::schedule_width_m,
             "b_σ, width of the schedule σ = exp(−(|s|/b_σ)^p) [m], finite and > 0.")
      .field("schedule_exponent", &Cfg::schedule_exponent,
             "p, exponent of the schedule [-], finite and in [1, 16].")
      .field("stopping_deceleration_m_per_s2", &Cfg::stopping_deceleration_m_per_s2,
             "a_p, deceleration of the predicted stopping point x_p = x + ẋ|ẋ|/(2a_p) [m/s²], "
             "finite and > 0 (kStoppingPoint only).")
      .field("rate_filter_hz", &Cfg::rate_filter_hz,
             "f_f, cut-off of the band-limited differentiator that estimates ẋ from x (see "
             "BandLimitedDifferentiator) [Hz], > 0 and < the Nyquist frequency 1/(2T_s).")
      .field("acceleration_source", &Cfg::acceleration_source, "The accelerometer that feeds x3.")
      .field("friction_compensation_V", &Cfg::friction_compensation_V,
             "f̂_c/k_u, amplitude of the Coulomb-friction feed-forward u_f = f̂_c/k_u·tanh(ẋ̂/v_f) "
             "added to the law before saturation [V], finite and >= 0")
      .field("friction_compensation_velocity_m_per_s", &Cfg::friction_compensation_velocity_m_per_s,
             "v_f, velocity scale of the tanh in the friction feed-forward [m/s], > 0.")
      .field("u_max_V", &Cfg::u_max_V, "u_max, command saturation |u| ≤ u_max [V], finite and > 0.")
      .field(
          "slew_rate_V_per_s", &Cfg::slew_rate_V_per_s,
          "Optional slew limit |u_k − u_{k−1}| ≤ slew·T_s [V/s], > 0; +inf (default) disables it.")
      .field("enable_ramp_s", &Cfg::enable_ramp_s,
             "T_ramp, time over which SetEnabled ramps the output gain between 0 and 1 [s], finite "
             "and >= 0 (0: switch at once).")
      .field("start_enabled", &Cfg::start_enabled,
             "Whether the controller is enabled after construction and Reset (simulation: true");
  m.def("validate_adaptive_weighted_config", py::overload_cast<const Cfg&>(&Validate),
        py::arg("config"), "Raises ValueError naming the first invalid field.");

  using Sig = AdaptiveWeightedSignals;
  Struct<Sig>(m, "AdaptiveWeightedSignals", "Internal signals of the latest step.")
      .readonly("time_s", &Sig::time_s, "t_k of the sensors [s]")
      .readonly("deformation_m", &Sig::deformation_m, "x_k = x_s − x_b [m]")
      .readonly("deformation_rate_m_per_s", &Sig::deformation_rate_m_per_s,
                "ẋ̂_k, band-limited derivative of x [m/s]")
      .readonly("acceleration_m_per_s2", &Sig::acceleration_m_per_s2,
                "a_k, the accelerometer signal fed to G1 [m/s²]")
      .readonly("rho", &Sig::rho, "ρ_k = ρ(x_k), or fixed_rho [-]")
      .readonly("schedule_signal_m", &Sig::schedule_signal_m,
                "s_k: x_p (stopping point) or x_k; 0 if constant")
      .readonly("sigma", &Sig::sigma, "σ_k of the gain schedule (1 for kConstant) [-]")
      .readonly("x3_m_per_s2", &Sig::x3_m_per_s2, "virtual state x3 = G1·a [m/s²]")
      .readonly("x4_m", &Sig::x4_m, "virtual state x4 = G2·x [m]")
      .readonly("command_unsaturated_V", &Sig::command_unsaturated_V,
                "K·[x, ẋ̂, x3, x4] before saturation and ramp [V]")
      .readonly("enable_gain", &Sig::enable_gain, "α_k ∈ [0, 1], the bumpless-enable ramp [-]")
      .readonly("command_V", &Sig::command_V, "u_k sent to the drive [V]")
      .readonly("saturated", &Sig::saturated, "|K·x| exceeded u_max")
      .readonly("slew_limited", &Sig::slew_limited, "the slew limit clipped the command")
      .readonly("status", &Sig::status, "status of the latest step");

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
