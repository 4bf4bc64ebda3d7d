// Bindings for the synthesis and analysis of cpp/synthesis: Theorem 2 (synthesis), Theorem 1
// (analysis), the two-pass design procedure and its certification levels. Registered after the
// posterior bindings, which own DesignSpec.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "binding_util.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/synthesis_result.hpp"
#include "synthesis/theorem1.hpp"
#include "synthesis/theorem2.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

#define AS_RO(cls, T, f) cls.def_readonly(#f, &T::f)
#define AS_RW(cls, T, f) cls.def_readwrite(#f, &T::f)

template <class R>
std::string StatusRepr(const char* cls, const R& r) {
  return std::string("<") + cls + " " + SynthesisStatusName(r.status) + ": " + r.message + ">";
}

}  // namespace

void DefineDesign(py::module_& m) {
  py::class_<AugmentedSystem> as(m, "AugmentedSystem",
                                 "x' = A x + B u(t - tau) + E w, z = C x + D u(t - tau) + F w "
                                 "(eqs. 10-11), stroke output C_x.");
  AS_RO(as, AugmentedSystem, A);
  AS_RO(as, AugmentedSystem, B);
  AS_RO(as, AugmentedSystem, E);
  AS_RO(as, AugmentedSystem, C);
  AS_RO(as, AugmentedSystem, D);
  AS_RO(as, AugmentedSystem, F);
  AS_RO(as, AugmentedSystem, C_x);
  py::class_<Vertex> vx(m, "Vertex", "One vertex of the parameter box, unscaled and scaled.");
  AS_RO(vx, Vertex, point);
  AS_RO(vx, Vertex, m_d_kg);
  AS_RO(vx, Vertex, system);
  AS_RO(vx, Vertex, scaled);
  m.def("make_augmented_system", &MakeAugmentedSystem, py::arg("spec"), py::arg("point"),
        "Eqs. (10)-(11) at one parameter point (physical units).");
  m.def("enumerate_vertices", &EnumerateVertices, py::arg("spec"),
        "The vertices of the box of `spec` (up to 32).");

  py::enum_<SynthesisStatus>(m, "SynthesisStatus", "Outcome of a synthesis or certification.")
      .value("not_run", SynthesisStatus::kNotRun)
      .value("feasible", SynthesisStatus::kFeasible)
      .value("infeasible", SynthesisStatus::kInfeasible)
      .value("numerical_trouble", SynthesisStatus::kNumericalTrouble);

  py::class_<SynthesisMargin> sm(m, "SynthesisMargin",
                                 "Recomputed margin of one LMI (positive means it holds).");
  AS_RO(sm, SynthesisMargin, name);
  AS_RO(sm, SynthesisMargin, margin);
  sm.def("__repr__", [](const SynthesisMargin& s) {
    return "<SynthesisMargin " + s.name + " = " + std::to_string(s.margin) + ">";
  });

  py::class_<SynthesisResult> sr(m, "SynthesisResult", "Outcome of a Theorem 2 synthesis.");
  AS_RO(sr, SynthesisResult, status);
  AS_RO(sr, SynthesisResult, message);
  AS_RO(sr, SynthesisResult, gamma);
  AS_RO(sr, SynthesisResult, epsilon);
  AS_RO(sr, SynthesisResult, tau_bar);
  AS_RO(sr, SynthesisResult, K);
  AS_RO(sr, SynthesisResult, K_vertices);
  AS_RO(sr, SynthesisResult, X);
  AS_RO(sr, SynthesisResult, Zbar);
  AS_RO(sr, SynthesisResult, Y);
  AS_RO(sr, SynthesisResult, N1bar);
  AS_RO(sr, SynthesisResult, N2bar);
  AS_RO(sr, SynthesisResult, margins);
  AS_RO(sr, SynthesisResult, iterations);
  AS_RO(sr, SynthesisResult, solve_time_s);
  AS_RO(sr, SynthesisResult, vertex_count);
  AS_RO(sr, SynthesisResult, solve_count);
  AS_RO(sr, SynthesisResult, gamma_lower_bound);
  sr.def_property_readonly("feasible", &SynthesisResult::feasible);
  sr.def("min_margin", &SynthesisResult::MinMargin);
  sr.def("__repr__", [](const SynthesisResult& r) { return StatusRepr("SynthesisResult", r); });

  py::class_<CertificationResult> cr(m, "CertificationResult",
                                     "Outcome of a Theorem 1 analysis of a fixed gain.");
  AS_RO(cr, CertificationResult, status);
  AS_RO(cr, CertificationResult, message);
  AS_RO(cr, CertificationResult, gamma);
  AS_RO(cr, CertificationResult, tau_bar);
  AS_RO(cr, CertificationResult, with_constraints);
  AS_RO(cr, CertificationResult, K);
  AS_RO(cr, CertificationResult, K_vertices);
  AS_RO(cr, CertificationResult, P);
  AS_RO(cr, CertificationResult, Z);
  AS_RO(cr, CertificationResult, N1);
  AS_RO(cr, CertificationResult, N2);
  AS_RO(cr, CertificationResult, margins);
  AS_RO(cr, CertificationResult, iterations);
  AS_RO(cr, CertificationResult, solve_time_s);
  AS_RO(cr, CertificationResult, vertex_count);
  AS_RO(cr, CertificationResult, solve_count);
  cr.def_property_readonly("certified", &CertificationResult::certified);
  cr.def("min_margin", &CertificationResult::MinMargin);
  cr.def("__repr__",
         [](const CertificationResult& r) { return StatusRepr("CertificationResult", r); });

  py::enum_<DesignMode>(m, "DesignMode", "What the second pass of the design optimises.")
      .value("gamma_optimal", DesignMode::kGammaOptimal)
      .value("isolation", DesignMode::kIsolation)
      .value("minimum_gain", DesignMode::kMinimumGain)
      .value("scheduled", DesignMode::kScheduled);

  py::class_<DesignOptions> dopt(m, "DesignOptions", "Options of design_controller().");
  DefKeywordInit(dopt);
  AS_RW(dopt, DesignOptions, mode);
  AS_RW(dopt, DesignOptions, gamma_rel_tol);
  AS_RW(dopt, DesignOptions, delta);
  AS_RW(dopt, DesignOptions, second_pass_epsilon);
  AS_RW(dopt, DesignOptions, skyhook_N_s_per_m);
  AS_RW(dopt, DesignOptions, damping_cancellation_N_s_per_m);
  AS_RW(dopt, DesignOptions, certify_full_box);
  AS_RW(dopt, DesignOptions, stroke_stiffness_N_per_m);
  AS_RW(dopt, DesignOptions, stroke_damping_N_s_per_m);
  AS_RW(dopt, DesignOptions, comfort_target_weight);
  AS_RW(dopt, DesignOptions, gain_schedule);
  AS_RW(dopt, DesignOptions, schedule_width_m);
  AS_RW(dopt, DesignOptions, schedule_exponent);
  AS_RW(dopt, DesignOptions, stopping_deceleration_m_per_s2);

  py::class_<CertificationLevels> cl(m, "CertificationLevels",
                                     "Theorem 1 over the rho-robust box (1) and the full box (2).");
  AS_RO(cl, CertificationLevels, level1);
  AS_RO(cl, CertificationLevels, level2);
  cl.def("highest", &CertificationLevels::highest);

  py::class_<ControllerDesign> cd(m, "ControllerDesign", "Result of design_controller().");
  AS_RO(cd, ControllerDesign, status);
  AS_RO(cd, ControllerDesign, message);
  AS_RO(cd, ControllerDesign, spec);
  AS_RO(cd, ControllerDesign, options);
  AS_RO(cd, ControllerDesign, gamma_min);
  AS_RO(cd, ControllerDesign, second_pass);
  AS_RO(cd, ControllerDesign, K);
  AS_RO(cd, ControllerDesign, target_gain);
  AS_RO(cd, ControllerDesign, K_stroke);
  AS_RO(cd, ControllerDesign, target_gain_stroke);
  cd.def_property_readonly("scheduled", &ControllerDesign::scheduled);
  cd.def("gain_vertices", &ControllerDesign::gain_vertices);
  AS_RO(cd, ControllerDesign, certification);
  AS_RO(cd, ControllerDesign, total_time_s);
  cd.def_property_readonly("ok", &ControllerDesign::ok);
  cd.def("__repr__", [](const ControllerDesign& d) { return StatusRepr("ControllerDesign", d); });

  const auto release = py::call_guard<py::gil_scoped_release>();
  m.def("solve_theorem2", &SolveTheorem2, py::arg("plant"), py::arg("spec"), py::arg("gamma"),
        py::arg("epsilon"), py::arg("options") = SdpOptions{}, release,
        "Theorem 2 (math.md §3.4) at fixed gamma and epsilon over every vertex of `spec`.");
  m.def("solve_theorem2_target_gain", &SolveTheorem2TargetGain, py::arg("plant"), py::arg("spec"),
        py::arg("gamma"), py::arg("epsilon"), py::arg("target_gain"),
        py::arg("options") = SdpOptions{}, release,
        "Second pass: the point of (32)-(33) with gain closest to target_gain (X-weighted).");
  m.def("solve_theorem2_scheduled_target_gain", &SolveTheorem2ScheduledTargetGain, py::arg("plant"),
        py::arg("spec"), py::arg("gamma"), py::arg("epsilon"), py::arg("target_gains"),
        py::arg("target_weights") = std::vector<double>{}, py::arg("options") = SdpOptions{},
        release, "Scheduled second pass: one Y_j per target gain, a common X (issue 13).");
  m.def("stroke_target_increment", &StrokeTargetIncrement, py::arg("plant"),
        py::arg("options") = DesignOptions{},
        "Delta K_t of the scheduled mode's sigma = 0 target [V/m, V s/m, V s^2/m, V/m].");
  py::enum_<GammaSearchMethod>(m, "GammaSearchMethod", "How minimize_gamma searches gamma.")
      .value("bound_then_verify", GammaSearchMethod::kBoundThenVerify)
      .value("scan_bisection", GammaSearchMethod::kScanBisection);
  m.def("theorem2_gamma_bound", &Theorem2GammaBound, py::arg("plant"), py::arg("spec"),
        py::arg("epsilon"), py::arg("options") = SdpOptions{}, release,
        "min gamma^2 of Theorem 2 at epsilon without the constraints (33): a lower bound.");
  m.def("minimize_gamma", &MinimizeGamma, py::arg("plant"), py::arg("spec"),
        py::arg("rel_tol") = 1e-3, py::arg("method") = GammaSearchMethod::kBoundThenVerify, release,
        "gamma_min of Theorem 2 over spec.epsilon_grid.");
  m.def("maximize_tau_bar", &MaximizeTauBar, py::arg("plant"), py::arg("spec"), py::arg("gamma"),
        py::arg("rel_tol") = 1e-2, py::arg("tau_limit_s") = 1.0, release,
        "tau_bar_max of Theorem 2 at a fixed gamma (bisection; feasible for some epsilon).");
  using K1 = const Eigen::RowVector4d&;
  using KV = const GainVertices&;
  m.def("check_theorem1",
        py::overload_cast<const DesignSpec&, K1, double, bool, const SdpOptions&>(&CheckTheorem1),
        py::arg("spec"), py::arg("K"), py::arg("gamma"), py::arg("with_constraints") = true,
        py::arg("options") = SdpOptions{}, release,
        "Theorem 1 (math.md §3.3) for the fixed gain K at the given gamma.");
  m.def("check_theorem1",
        py::overload_cast<const DesignSpec&, KV, double, bool, const SdpOptions&>(&CheckTheorem1),
        py::arg("spec"), py::arg("K"), py::arg("gamma"), py::arg("with_constraints") = true,
        py::arg("options") = SdpOptions{}, release,
        "Theorem 1 for a scheduled gain: K is the list of its vertex gains.");
  m.def("certify_gain", py::overload_cast<const DesignSpec&, K1, bool, double>(&CertifyGain),
        py::arg("spec"), py::arg("K"), py::arg("with_constraints") = true,
        py::arg("rel_tol") = 1e-3, release,
        "The smallest gamma Theorem 1 certifies for K over the box of `spec`.");
  m.def("certify_gain", py::overload_cast<const DesignSpec&, KV, bool, double>(&CertifyGain),
        py::arg("spec"), py::arg("K"), py::arg("with_constraints") = true,
        py::arg("rel_tol") = 1e-3, release,
        "CertifyGain of a scheduled gain (K: the list of its vertex gains).");
  m.def("certify_levels",
        py::overload_cast<const PlantParams&, const DesignSpec&, K1, bool>(&CertifyLevels),
        py::arg("plant"), py::arg("spec"), py::arg("K"), py::arg("certify_full_box") = true,
        release, "Certification levels 1 (rho-robust box) and 2 (full box) of K.");
  m.def("certify_levels",
        py::overload_cast<const PlantParams&, const DesignSpec&, KV, bool>(&CertifyLevels),
        py::arg("plant"), py::arg("spec"), py::arg("K"), py::arg("certify_full_box") = true,
        release, "Certification levels 1 and 2 of a scheduled gain (its vertex gains).");
  m.def(
      "design_controller",
      [](const PlantParams& plant, const DesignSpec& spec, const DesignOptions& options,
         const DesignProgress& progress) {
        py::gil_scoped_release nogil;
        return DesignController(plant, spec, options, progress);
      },
      py::arg("plant"), py::arg("spec"), py::arg("options") = DesignOptions{},
      py::arg("progress") = nullptr,
      "The offline design (math.md §3.7): gamma_min, the second pass, certification levels. "
      "progress(stage, done, total) is called after each stage.");
  m.def("isolation_design_spec", &IsolationDesignSpec, py::arg("plant"),
        "The shipped default weights of the isolation design mode (see the C++ doc comment).");
  m.def("rho_robust_box", &RhoRobustBox, py::arg("spec"), py::arg("plant"),
        "spec with the level-1 box: rho interval and k_u range on the nominal plant.");
  m.def("full_box", &FullBox, py::arg("spec"), py::arg("plant"),
        "spec with the level-2 box: rho, m_d, k_s, c_s and k_u (32 vertices).");
  m.def("isolation_target_gain", &IsolationTargetGain, py::arg("spec"), py::arg("plant"),
        py::arg("options") = DesignOptions{},
        "K_t of the isolation mode [V/m, V s/m, V s^2/m, V/m].");
}

}  // namespace activeseat::bindings
