// Bindings for cpp/ident: component and 1-DOF plant identification (Ceres), fit results and
// the write-back to plant parameters.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "common/config_error.hpp"
#include "ident/component_fit.hpp"
#include "ident/fit_options.hpp"
#include "ident/fit_parameter.hpp"
#include "ident/fit_result.hpp"
#include "ident/fit_to_params.hpp"
#include "ident/input_interpolation.hpp"
#include "ident/plant_fit.hpp"
#include "ident/smoothed_derivative.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

void DefineIdent(py::module_& m) {
  Struct<FitParameter> fp(m, "FitParameter",
                          "A named scalar parameter of a fit (cpp/ident/fit_parameter.hpp).");
  fp.keyword_init();
  fp.field("name", &FitParameter::name,
           "e.g. \"alpha_N_per_m\" (SI unit in the name, as in PlantParams)")
      .field("value", &FitParameter::value,
             "initial guess, or the fixed value when `fixed` [unit of the name]")
      .field("lower", &FitParameter::lower,
             "lower bound, < upper; the initial value must lie within the bounds")
      .field("upper", &FitParameter::upper, "upper bound")
      .field("fixed", &FitParameter::fixed,
             "true: held at `value`, excluded from the fit and the covariance")
      .field("scale", &FitParameter::scale,
             "Typical magnitude [unit of the name], > 0: the solver works on value/scale")
      .field("start_lower", &FitParameter::start_lower,
             "Range of the multi-start draws (FitOptions::num_starts > 1) [unit of the name], "
             "within the bounds.")
      .field("start_upper", &FitParameter::start_upper,
             "upper end of the start range [unit of the name]")
      .repr([](const FitParameter& p) {
        return "FitParameter(" + p.name + " = " + FormatValue(p.value) + " in [" +
               FormatValue(p.lower) + ", " + FormatValue(p.upper) + "]" +
               (p.fixed ? ", fixed)" : ")");
      });

  py::enum_<LossKind>(m, "LossKind")
      .value("trivial", LossKind::kTrivial)
      .value("huber", LossKind::kHuber)
      .value("cauchy", LossKind::kCauchy);
  py::enum_<StdErrorKind>(m, "StdErrorKind")
      .value("classic", StdErrorKind::kClassic)
      .value("sandwich", StdErrorKind::kSandwich);
  py::enum_<InputInterpolation>(m, "InputInterpolation")
      .value("zoh", InputInterpolation::kZoh)
      .value("linear", InputInterpolation::kLinear)
      .value("cubic", InputInterpolation::kCubic)
      .value("bandlimited", InputInterpolation::kBandlimited)
      .value("bandlimited_periodic", InputInterpolation::kBandlimitedPeriodic);
  m.def("interpolate_input", &InterpolateInput, py::arg("u"), py::arg("kind"),
        py::arg("points_per_interval"), py::arg("periodic") = false,
        py::arg("field") = "interpolation",
        "Values on P + 1 points per sample interval (cpp/ident/input_interpolation.hpp).");
  Struct<FitOptions> fo(m, "FitOptions", "Solver and multi-start options of the fits.");
  fo.keyword_init();
  fo.field("loss", &FitOptions::loss, "robust loss, see LossKind")
      .field("loss_scale", &FitOptions::loss_scale, "a, in the unit of the residual (N or m), > 0.")
      .field("max_iterations", &FitOptions::max_iterations,
             "Levenberg–Marquardt iterations per start, >= 1")
      .field("function_tolerance", &FitOptions::function_tolerance,
             "Ceres: stop when |Δcost|/cost < this, > 0")
      .field("gradient_tolerance", &FitOptions::gradient_tolerance,
             "Ceres: stop when max |projected gradient| < this, > 0")
      .field("parameter_tolerance", &FitOptions::parameter_tolerance,
             "Ceres: stop when |Δθ| < this·(|θ| + this), > 0")
      .field("num_starts", &FitOptions::num_starts,
             "Number of starts, >= 1: the first is the parameters' `value`, the others are drawn "
             "from [start_lower, start_upper] of each free parameter with a std::mt19937_64 seeded "
             "by `seed`.")
      .field("seed", &FitOptions::seed, "seed of the multi-start draws")
      .field("identifiability_rcond", &FitOptions::identifiability_rcond,
             "Identifiability threshold: the fit is \"not identifiable\" when σ_min/σ_max of the "
             "Jacobian with unit-norm columns (free parameters) is below this, in (0, 1).")
      .field("std_errors", &FitOptions::std_errors, "see StdErrorKind")
      .field("hac_lag", &FitOptions::hac_lag, "L of the sandwich, >= 0")
      .field("progress", &FitOptions::progress, "optional, see FitProgressCallback");
  m.def("validate_fit_options", py::overload_cast<const FitOptions&>(&Validate),
        py::arg("options"));

  py::enum_<FitStatus>(m, "FitStatus")
      .value("not_run", FitStatus::kNotRun)
      .value("converged", FitStatus::kConverged)
      .value("no_convergence", FitStatus::kNoConvergence)
      .value("not_identifiable", FitStatus::kNotIdentifiable)
      .value("failed", FitStatus::kFailed);
  Struct<FitResult>(m, "FitResultData", "Raw result of a fit (C++ FitResult).")
      .def(py::init<>())
      .field("status", &FitResult::status, "outcome of the fit")
      .field("message", &FitResult::message, "what happened, in words")
      .field("model", &FitResult::model, "\"component\" or \"plant_1dof\"")
      .field("names", &FitResult::names, "all parameters, in the model's order")
      .field("values", &FitResult::values, "fitted (or fixed) values; NaN where not identifiable")
      .field("std_errors", &FitResult::std_errors,
             "Standard errors [unit of the name] by FitOptions::std_errors: √diag(σ̂²·(JᵀJ)⁻¹) from "
             "ceres::Covariance, with σ̂² = Σr²/(N − p), or the sandwich")
      .field("classic_std_errors", &FitResult::classic_std_errors,
             "The classic √diag(σ̂²·(JᵀJ)⁻¹) whatever FitOptions::std_errors (equal to std_errors "
             "for kClassic).")
      .field("std_error_method", &FitResult::std_error_method, "\"classic\" or \"sandwich\"")
      .field("hac_lag", &FitResult::hac_lag, "L used by the sandwich (0 for classic)")
      .field("durbin_watson", &FitResult::durbin_watson,
             "Durbin–Watson statistic of the fit residuals, Σ(r_k − r_{k−1})²/Σr_k² within records "
             "(≈ 2 for white residuals, → 0 for strongly positively correlated ones) [-].")
      .field("residual_lag1", &FitResult::residual_lag1,
             "lag-1 autocorrelation of the residuals, within records [-]")
      .field("residuals_autocorrelated", &FitResult::residuals_autocorrelated,
             "True when |residual_lag1| > 0.5 (Durbin–Watson < 1): the classic standard errors are "
             "then too small")
      .field("failed_starts", &FitResult::failed_starts,
             "starts whose solve failed (e.g. non-finite model output)")
      .field("solver_log", &FitResult::solver_log,
             "Ceres/glog lines logged during the fit (\"WARNING: ...\"), kept off stderr.")
      .field("fixed", &FitResult::fixed, "true for parameters held fixed")
      .field("free_names", &FitResult::free_names, "the fitted parameters")
      .field("covariance", &FitResult::covariance,
             "over free_names [units of the names]; empty if not known")
      .field("correlation", &FitResult::correlation, "over free_names [-]; empty if not known")
      .field(
          "unidentifiable", &FitResult::unidentifiable,
          "Names of the free parameters in the near-null space of the Jacobian (kNotIdentifiable).")
      .field("cost", &FitResult::cost, "final ½·Σρ(r_k) of the fit data (with the robust loss)")
      .field("residual_std", &FitResult::residual_std,
             "σ̂ = √(Σr²/(N − p)) on the fit data [unit of the residual]")
      .field("fit_nrmse", &FitResult::fit_nrmse,
             "NRMSE = RMS(ŷ − y)/(max y − min y) and R² = 1 − Σ(ŷ − y)²/Σ(y − ȳ)² on the fit data.")
      .field("fit_r2", &FitResult::fit_r2, "R² on the fit records [-]")
      .field("validation_nrmse", &FitResult::validation_nrmse,
             "the same on the validation records; NaN if none given")
      .field("validation_r2", &FitResult::validation_r2, "R² on the validation records [-]")
      .field("jacobian_rcond", &FitResult::jacobian_rcond,
             "σ_min/σ_max of the column-normalised Jacobian [-]")
      .field("num_residuals", &FitResult::num_residuals, "N, samples of the fit data")
      .field("iterations", &FitResult::iterations,
             "Levenberg–Marquardt iterations of the winning start")
      .field("total_iterations", &FitResult::total_iterations, "over all starts")
      .field("num_starts", &FitResult::num_starts, "starts run")
      .field("best_start", &FitResult::best_start,
             "index of the winning start (0 = the given initial values)")
      .field("wall_time_s", &FitResult::wall_time_s,
             "total time of the fit, all starts and the covariance [s]");

  // ---- component ----
  Struct<ComponentRecord> cr(m, "ComponentRecord", "One force–motion record.");
  cr.keyword_init();
  cr.field("name", &ComponentRecord::name, "label for messages, e.g. the file name")
      .field("time_s", &ComponentRecord::time_s, "t_k [s]")
      .field("deformation_m", &ComponentRecord::deformation_m, "x_k, suspension deformation [m]")
      .field("deformation_rate_m_per_s", &ComponentRecord::deformation_rate_m_per_s,
             "ẋ_k [m/s]; empty: derived from deformation_m by SmoothedDerivative with "
             "ComponentFitConfig::rate_half_window.")
      .field("force_N", &ComponentRecord::force_N,
             "measured force of the element, positive opposing extension [N]");
  Struct<ComponentFitConfig> cc(m, "ComponentFitConfig", "The component model's setup.");
  cc.keyword_init();
  cc.field("parameters", &ComponentFitConfig::parameters, "the model's parameters")
      .field("substeps", &ComponentFitConfig::substeps, "RK4 steps per sample interval, 1..100")
      .field("rate_half_window", &ComponentFitConfig::rate_half_window,
             "m of SmoothedDerivative when a record has no rate, 1..1000");
  Struct<ComponentPrediction>(m, "ComponentPrediction",
                              "Prediction of the component model for one record.")
      .readonly("force_N", &ComponentPrediction::force_N, "F̂_k [N]")
      .readonly("hysteresis_state", &ComponentPrediction::hysteresis_state,
                "z_k [m^(1/n)·…, m for n = 1 and A = 1]")
      .readonly("deformation_rate_m_per_s", &ComponentPrediction::deformation_rate_m_per_s,
                "ẋ_k used (measured or derived) [m/s]");
  m.def("default_component_parameters", &DefaultComponentParameters);
  m.def("fit_component", &FitComponent, py::arg("fit"), py::arg("validation"), py::arg("config"),
        py::arg("options"), py::call_guard<py::gil_scoped_release>());
  m.def("predict_component", &PredictComponent, py::arg("record"), py::arg("config"),
        py::arg("values"));
  m.def(
      "component_residuals",
      [](const std::vector<ComponentRecord>& recs, const ComponentFitConfig& config) {
        std::vector<double> r;
        Eigen::MatrixXd j;
        ComponentResiduals(recs, config, &r, &j);
        return py::make_tuple(r, j);
      },
      py::arg("records"), py::arg("config"));

  // ---- 1-DOF plant ----
  Struct<PlantRecord> pr(m, "PlantRecord", "One seat experiment (inputs and response).");
  pr.keyword_init();
  pr.field("name", &PlantRecord::name, "label for messages")
      .field("time_s", &PlantRecord::time_s, "t_k [s]")
      .field("platform_acceleration_m_per_s2", &PlantRecord::platform_acceleration_m_per_s2,
             "ẍ_b, platform acceleration [m/s²]; empty = no platform motion.")
      .field("command_V", &PlantRecord::command_V,
             "u_k, actuator command [V] (or a measured actuator force [N] with k_u = 1 N/V)")
      .field("deformation_m", &PlantRecord::deformation_m, "Measured response x = x_s − x_b [m].")
      .field("command_interpolation", &PlantRecord::command_interpolation,
             "How command_V is continued between samples (see InputInterpolation): kZoh for a DAC "
             "command, kBandlimited for a measured force.")
      .field("platform_acceleration_interpolation",
             &PlantRecord::platform_acceleration_interpolation,
             "How the platform acceleration is continued between samples.");
  Struct<PlantInitialState> pis(m, "PlantInitialState",
                                "Initial state of a plant simulation (x0 NaN: first sample).");
  pis.keyword_init();
  pis.field("x0_m", &PlantInitialState::x0_m, "initial deformation [m]; NaN: the first sample")
      .field("v0_m_per_s", &PlantInitialState::v0_m_per_s, "initial deformation rate [m/s]")
      .field("z0_m", &PlantInitialState::z0_m, "Bouc–Wen state [m for A = 1, n = 1]");
  Struct<Plant1DofTerms> pt(m, "Plant1DofTerms", "Terms of the 1-DOF model.");
  pt.keyword_init();
  pt.field("friction", &Plant1DofTerms::friction, "f_c·tanh(ẋ/v_ε)")
      .field("bouc_wen", &Plant1DofTerms::bouc_wen, "α·z with the Bouc–Wen state");
  Struct<Plant1DofConfig> pc(m, "Plant1DofConfig", "The 1-DOF plant model's setup.");
  pc.keyword_init();
  pc.field("parameters", &Plant1DofConfig::parameters, "the model's parameters")
      .field("terms", &Plant1DofConfig::terms, "the terms of the model")
      .field("substeps", &Plant1DofConfig::substeps, "RK4 steps per sample interval, 1..100")
      .field("estimate_initial_deformation", &Plant1DofConfig::estimate_initial_deformation,
             "Fit the initial deformation of every fit record as a nuisance parameter \"x0_m[b]\" "
             "[m] (appended to FitResult's parameters), started at the first measured sample.")
      .field("estimate_initial_state", &Plant1DofConfig::estimate_initial_state,
             "Also fit ẋ0 (\"v0_m_per_s[b]\" [m/s], started at the finite difference of the first "
             "samples) and z0 (\"z0_m[b]\", started at 0) of every fit record: for records that do "
             "not start at rest (steady state from the first sample).")
      .field("skip_s", &Plant1DofConfig::skip_s,
             "Leave the first skip_s seconds of every record (fit and validation) out of the cost "
             "and the metrics [s], >= 0 (a transient window)")
      .field("periodic", &Plant1DofConfig::periodic,
             "The records are one period of a periodic excitation (an integer number of periods): "
             "the model is first run over one extra period (wrapping the inputs around)");
  Struct<Plant1DofPrediction>(m, "Plant1DofPrediction",
                              "Prediction of the 1-DOF plant model for one record.")
      .readonly("deformation_m", &Plant1DofPrediction::deformation_m, "x̂_k [m]")
      .readonly("deformation_rate_m_per_s", &Plant1DofPrediction::deformation_rate_m_per_s,
                "ẋ̂_k [m/s]")
      .readonly("hysteresis_state", &Plant1DofPrediction::hysteresis_state, "z_k");
  m.def("default_plant_1dof_parameters", &DefaultPlant1DofParameters);
  m.def("fit_plant_1dof", &FitPlant1Dof, py::arg("fit"), py::arg("validation"), py::arg("config"),
        py::arg("options"), py::call_guard<py::gil_scoped_release>());
  m.def("simulate_plant_1dof", &SimulatePlant1Dof, py::arg("record"), py::arg("config"),
        py::arg("values"), py::arg("initial") = PlantInitialState{});
  m.def(
      "plant_1dof_residuals",
      [](const std::vector<PlantRecord>& recs, const Plant1DofConfig& config) {
        std::vector<double> r;
        Eigen::MatrixXd j;
        Plant1DofResiduals(recs, config, &r, &j);
        return py::make_tuple(r, j);
      },
      py::arg("records"), py::arg("config"));

  Struct<Plant2DofConfig> p2(m, "Plant2DofConfig", "The 2-DOF plant model's setup.");
  p2.keyword_init();
  p2.field("parameters", &Plant2DofConfig::parameters, "the model's parameters")
      .field("terms", &Plant2DofConfig::terms,
             "friction and Bouc–Wen switches, as for the 1-DOF model")
      .field("substeps", &Plant2DofConfig::substeps, "RK4 steps per sample interval, 1..100")
      .field("estimate_initial_deformation", &Plant2DofConfig::estimate_initial_deformation,
             "as Plant1DofConfig")
      .field("estimate_initial_state", &Plant2DofConfig::estimate_initial_state,
             "as Plant1DofConfig (ẋ0, z0; y = ẏ = 0)")
      .field("skip_s", &Plant2DofConfig::skip_s, "as Plant1DofConfig")
      .field("periodic", &Plant2DofConfig::periodic, "as Plant1DofConfig");
  m.def("default_plant_2dof_parameters", &DefaultPlant2DofParameters);
  m.def("fit_plant_2dof", &FitPlant2Dof, py::arg("fit"), py::arg("validation"), py::arg("config"),
        py::arg("options"), py::call_guard<py::gil_scoped_release>());
  m.def("simulate_plant_2dof", &SimulatePlant2Dof, py::arg("record"), py::arg("config"),
        py::arg("values"), py::arg("initial") = PlantInitialState{});
  m.def(
      "plant_2dof_residuals",
      [](const std::vector<PlantRecord>& recs, const Plant2DofConfig& config) {
        std::vector<double> r;
        Eigen::MatrixXd j;
        Plant2DofResiduals(recs, config, &r, &j);
        return py::make_tuple(r, j);
      },
      py::arg("records"), py::arg("config"));

  m.def("smoothed_derivative", &SmoothedDerivative, py::arg("time_s"), py::arg("x"),
        py::arg("half_window"));
  m.def("apply_fit_to_plant_params", &ApplyFitToPlantParams, py::arg("result"), py::arg("base"),
        py::arg("name") = "");
}

}  // namespace activeseat::bindings
