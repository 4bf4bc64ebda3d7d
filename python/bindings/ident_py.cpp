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
  py::class_<FitParameter> fp(m, "FitParameter",
                              "A named scalar parameter of a fit (cpp/ident/fit_parameter.hpp).");
  DefKeywordInit(fp);
  fp.def_readwrite("name", &FitParameter::name)
      .def_readwrite("value", &FitParameter::value)
      .def_readwrite("lower", &FitParameter::lower)
      .def_readwrite("upper", &FitParameter::upper)
      .def_readwrite("fixed", &FitParameter::fixed)
      .def_readwrite("scale", &FitParameter::scale)
      .def_readwrite("start_lower", &FitParameter::start_lower)
      .def_readwrite("start_upper", &FitParameter::start_upper)
      .def("__repr__", [](const FitParameter& p) {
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
  py::class_<FitOptions> fo(m, "FitOptions", "Solver and multi-start options of the fits.");
  DefKeywordInit(fo);
  fo.def_readwrite("loss", &FitOptions::loss)
      .def_readwrite("loss_scale", &FitOptions::loss_scale)
      .def_readwrite("max_iterations", &FitOptions::max_iterations)
      .def_readwrite("function_tolerance", &FitOptions::function_tolerance)
      .def_readwrite("gradient_tolerance", &FitOptions::gradient_tolerance)
      .def_readwrite("parameter_tolerance", &FitOptions::parameter_tolerance)
      .def_readwrite("num_starts", &FitOptions::num_starts)
      .def_readwrite("seed", &FitOptions::seed)
      .def_readwrite("identifiability_rcond", &FitOptions::identifiability_rcond)
      .def_readwrite("std_errors", &FitOptions::std_errors)
      .def_readwrite("hac_lag", &FitOptions::hac_lag)
      .def_readwrite("progress", &FitOptions::progress,
                     "Callable(done, total, best_cost) after each start, or None.");
  m.def("validate_fit_options", py::overload_cast<const FitOptions&>(&Validate),
        py::arg("options"));

  py::enum_<FitStatus>(m, "FitStatus")
      .value("not_run", FitStatus::kNotRun)
      .value("converged", FitStatus::kConverged)
      .value("no_convergence", FitStatus::kNoConvergence)
      .value("not_identifiable", FitStatus::kNotIdentifiable)
      .value("failed", FitStatus::kFailed);
  py::class_<FitResult>(m, "FitResultData", "Raw result of a fit (C++ FitResult).")
      .def(py::init<>())
      .def_readwrite("status", &FitResult::status)
      .def_readwrite("message", &FitResult::message)
      .def_readwrite("model", &FitResult::model)
      .def_readwrite("names", &FitResult::names)
      .def_readwrite("values", &FitResult::values)
      .def_readwrite("std_errors", &FitResult::std_errors)
      .def_readwrite("classic_std_errors", &FitResult::classic_std_errors)
      .def_readwrite("std_error_method", &FitResult::std_error_method)
      .def_readwrite("hac_lag", &FitResult::hac_lag)
      .def_readwrite("durbin_watson", &FitResult::durbin_watson)
      .def_readwrite("residual_lag1", &FitResult::residual_lag1)
      .def_readwrite("residuals_autocorrelated", &FitResult::residuals_autocorrelated)
      .def_readwrite("failed_starts", &FitResult::failed_starts)
      .def_readwrite("solver_log", &FitResult::solver_log)
      .def_readwrite("fixed", &FitResult::fixed)
      .def_readwrite("free_names", &FitResult::free_names)
      .def_readwrite("covariance", &FitResult::covariance)
      .def_readwrite("correlation", &FitResult::correlation)
      .def_readwrite("unidentifiable", &FitResult::unidentifiable)
      .def_readwrite("cost", &FitResult::cost)
      .def_readwrite("residual_std", &FitResult::residual_std)
      .def_readwrite("fit_nrmse", &FitResult::fit_nrmse)
      .def_readwrite("fit_r2", &FitResult::fit_r2)
      .def_readwrite("validation_nrmse", &FitResult::validation_nrmse)
      .def_readwrite("validation_r2", &FitResult::validation_r2)
      .def_readwrite("jacobian_rcond", &FitResult::jacobian_rcond)
      .def_readwrite("num_residuals", &FitResult::num_residuals)
      .def_readwrite("iterations", &FitResult::iterations)
      .def_readwrite("total_iterations", &FitResult::total_iterations)
      .def_readwrite("num_starts", &FitResult::num_starts)
      .def_readwrite("best_start", &FitResult::best_start)
      .def_readwrite("wall_time_s", &FitResult::wall_time_s);

  // ---- component ----
  py::class_<ComponentRecord> cr(m, "ComponentRecord", "One force–motion record.");
  DefKeywordInit(cr);
  cr.def_readwrite("name", &ComponentRecord::name)
      .def_readwrite("time_s", &ComponentRecord::time_s)
      .def_readwrite("deformation_m", &ComponentRecord::deformation_m)
      .def_readwrite("deformation_rate_m_per_s", &ComponentRecord::deformation_rate_m_per_s)
      .def_readwrite("force_N", &ComponentRecord::force_N);
  py::class_<ComponentFitConfig> cc(m, "ComponentFitConfig", "The component model's setup.");
  DefKeywordInit(cc);
  cc.def_readwrite("parameters", &ComponentFitConfig::parameters)
      .def_readwrite("substeps", &ComponentFitConfig::substeps)
      .def_readwrite("rate_half_window", &ComponentFitConfig::rate_half_window);
  py::class_<ComponentPrediction>(m, "ComponentPrediction")
      .def_readonly("force_N", &ComponentPrediction::force_N)
      .def_readonly("hysteresis_state", &ComponentPrediction::hysteresis_state)
      .def_readonly("deformation_rate_m_per_s", &ComponentPrediction::deformation_rate_m_per_s);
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
  py::class_<PlantRecord> pr(m, "PlantRecord", "One seat experiment (inputs and response).");
  DefKeywordInit(pr);
  pr.def_readwrite("name", &PlantRecord::name)
      .def_readwrite("time_s", &PlantRecord::time_s)
      .def_readwrite("platform_acceleration_m_per_s2", &PlantRecord::platform_acceleration_m_per_s2)
      .def_readwrite("command_V", &PlantRecord::command_V)
      .def_readwrite("deformation_m", &PlantRecord::deformation_m)
      .def_readwrite("command_interpolation", &PlantRecord::command_interpolation)
      .def_readwrite("platform_acceleration_interpolation",
                     &PlantRecord::platform_acceleration_interpolation);
  py::class_<PlantInitialState> pis(m, "PlantInitialState",
                                    "Initial state of a plant simulation (x0 NaN: first sample).");
  DefKeywordInit(pis);
  pis.def_readwrite("x0_m", &PlantInitialState::x0_m)
      .def_readwrite("v0_m_per_s", &PlantInitialState::v0_m_per_s)
      .def_readwrite("z0_m", &PlantInitialState::z0_m);
  py::class_<Plant1DofTerms> pt(m, "Plant1DofTerms", "Terms of the 1-DOF model.");
  DefKeywordInit(pt);
  pt.def_readwrite("friction", &Plant1DofTerms::friction)
      .def_readwrite("bouc_wen", &Plant1DofTerms::bouc_wen);
  py::class_<Plant1DofConfig> pc(m, "Plant1DofConfig", "The 1-DOF plant model's setup.");
  DefKeywordInit(pc);
  pc.def_readwrite("parameters", &Plant1DofConfig::parameters)
      .def_readwrite("terms", &Plant1DofConfig::terms)
      .def_readwrite("substeps", &Plant1DofConfig::substeps)
      .def_readwrite("estimate_initial_deformation", &Plant1DofConfig::estimate_initial_deformation)
      .def_readwrite("estimate_initial_state", &Plant1DofConfig::estimate_initial_state)
      .def_readwrite("skip_s", &Plant1DofConfig::skip_s)
      .def_readwrite("periodic", &Plant1DofConfig::periodic);
  py::class_<Plant1DofPrediction>(m, "Plant1DofPrediction")
      .def_readonly("deformation_m", &Plant1DofPrediction::deformation_m)
      .def_readonly("deformation_rate_m_per_s", &Plant1DofPrediction::deformation_rate_m_per_s)
      .def_readonly("hysteresis_state", &Plant1DofPrediction::hysteresis_state);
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

  py::class_<Plant2DofConfig> p2(m, "Plant2DofConfig", "The 2-DOF plant model's setup.");
  DefKeywordInit(p2);
  p2.def_readwrite("parameters", &Plant2DofConfig::parameters)
      .def_readwrite("terms", &Plant2DofConfig::terms)
      .def_readwrite("substeps", &Plant2DofConfig::substeps)
      .def_readwrite("estimate_initial_deformation", &Plant2DofConfig::estimate_initial_deformation)
      .def_readwrite("estimate_initial_state", &Plant2DofConfig::estimate_initial_state)
      .def_readwrite("skip_s", &Plant2DofConfig::skip_s)
      .def_readwrite("periodic", &Plant2DofConfig::periodic);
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
