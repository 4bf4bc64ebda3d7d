// Bindings for cpp/synthesis/controller_file: the controller file (TOML) struct and its
// make/write/parse/load/save functions. Bad files raise ValueError naming the key.
//
// The design types it consumes (DesignMode, DesignOptions, CertificationResult,
// CertificationLevels, ControllerDesign, design_controller and the spec helpers) belong to the
// synthesis bindings; they are registered here only if no binding file registered them before
// (DefineControllerFile runs last in module.cpp), so this file works with and without them.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <typeinfo>

#include "binding_util.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/controller_file.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

#define AS_FIELD(cls, T, f) cls.def_readwrite(#f, &T::f)
#define AS_RO(cls, T, f) cls.def_readonly(#f, &T::f)

template <class T>
bool Registered() {
  return py::detail::get_type_info(typeid(T)) != nullptr;
}

// Fallback bindings of the design types (skipped type by type when already bound).
void DefineDesignTypes(py::module_& m) {
  if (!Registered<SynthesisStatus>())
    py::enum_<SynthesisStatus>(m, "SynthesisStatus", "Outcome of a synthesis.")
        .value("not_run", SynthesisStatus::kNotRun)
        .value("feasible", SynthesisStatus::kFeasible)
        .value("infeasible", SynthesisStatus::kInfeasible)
        .value("numerical_trouble", SynthesisStatus::kNumericalTrouble);
  if (!Registered<DesignMode>())
    py::enum_<DesignMode>(m, "DesignMode", "What the second pass optimises.")
        .value("gamma_optimal", DesignMode::kGammaOptimal)
        .value("isolation", DesignMode::kIsolation)
        .value("minimum_gain", DesignMode::kMinimumGain);
  if (!Registered<DesignOptions>()) {
    py::class_<DesignOptions> o(m, "DesignOptions", "Options of design_controller.");
    DefKeywordInit(o);
    o.def(py::init<>());
    AS_FIELD(o, DesignOptions, mode);
    AS_FIELD(o, DesignOptions, gamma_rel_tol);
    AS_FIELD(o, DesignOptions, delta);
    AS_FIELD(o, DesignOptions, second_pass_epsilon);
    AS_FIELD(o, DesignOptions, skyhook_N_s_per_m);
    AS_FIELD(o, DesignOptions, damping_cancellation_N_s_per_m);
    AS_FIELD(o, DesignOptions, certify_full_box);
  }
  if (!Registered<SynthesisMargin>()) {
    py::class_<SynthesisMargin> sm(m, "SynthesisMargin", "Recomputed margin of one LMI.");
    AS_RO(sm, SynthesisMargin, name);
    AS_RO(sm, SynthesisMargin, margin);
  }
  if (!Registered<SynthesisResult>()) {
    py::class_<SynthesisResult> r(m, "SynthesisResult", "Result of a Theorem 2 synthesis.");
    AS_RO(r, SynthesisResult, status);
    AS_RO(r, SynthesisResult, message);
    AS_RO(r, SynthesisResult, gamma);
    AS_RO(r, SynthesisResult, epsilon);
    AS_RO(r, SynthesisResult, tau_bar);
    AS_RO(r, SynthesisResult, K);
    AS_RO(r, SynthesisResult, margins);
    AS_RO(r, SynthesisResult, iterations);
    AS_RO(r, SynthesisResult, solve_time_s);
    AS_RO(r, SynthesisResult, vertex_count);
    AS_RO(r, SynthesisResult, solve_count);
    r.def("feasible", &SynthesisResult::feasible);
  }
  if (!Registered<CertificationResult>()) {
    py::class_<CertificationResult> c(m, "CertificationResult", "Result of a Theorem 1 check.");
    AS_RO(c, CertificationResult, status);
    AS_RO(c, CertificationResult, message);
    AS_RO(c, CertificationResult, gamma);
    AS_RO(c, CertificationResult, tau_bar);
    AS_RO(c, CertificationResult, with_constraints);
    AS_RO(c, CertificationResult, K);
    AS_RO(c, CertificationResult, margins);
    AS_RO(c, CertificationResult, vertex_count);
    AS_RO(c, CertificationResult, solve_time_s);
    c.def("certified", &CertificationResult::certified);
  }
  if (!Registered<CertificationLevels>()) {
    py::class_<CertificationLevels> l(m, "CertificationLevels", "Certification levels 1 and 2.");
    AS_RO(l, CertificationLevels, level1);
    AS_RO(l, CertificationLevels, level2);
    l.def("highest", &CertificationLevels::highest);
  }
  if (!Registered<ControllerDesign>()) {
    py::class_<ControllerDesign> d(m, "ControllerDesign", "Result of design_controller.");
    AS_RO(d, ControllerDesign, status);
    AS_RO(d, ControllerDesign, message);
    AS_RO(d, ControllerDesign, spec);
    AS_RO(d, ControllerDesign, options);
    AS_RO(d, ControllerDesign, gamma_min);
    AS_RO(d, ControllerDesign, second_pass);
    AS_RO(d, ControllerDesign, K);
    AS_RO(d, ControllerDesign, target_gain);
    AS_RO(d, ControllerDesign, certification);
    AS_RO(d, ControllerDesign, total_time_s);
    d.def("ok", &ControllerDesign::ok);
  }
  if (!py::hasattr(m, "design_controller"))
    m.def(
        "design_controller",
        [](const PlantParams& plant, const DesignSpec& spec, const DesignOptions& options) {
          py::gil_scoped_release release;
          return DesignController(plant, spec, options);
        },
        py::arg("plant"), py::arg("spec"), py::arg("options") = DesignOptions{},
        "The whole offline design (gamma_min, second pass, certification levels 1-2).");
  if (!py::hasattr(m, "isolation_design_spec"))
    m.def("isolation_design_spec", &IsolationDesignSpec, py::arg("plant"),
          "The weights of the isolation design mode (level-1 box).");
  if (!py::hasattr(m, "rho_robust_box"))
    m.def("rho_robust_box", &RhoRobustBox, py::arg("spec"), py::arg("plant"),
          "Level-1 box: rho interval and k_u range on the nominal plant.");
  if (!py::hasattr(m, "full_box"))
    m.def("full_box", &FullBox, py::arg("spec"), py::arg("plant"), "Level-2 box (32 vertices).");
}

// str or os.PathLike -> std::string.
std::string FsPath(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace

void DefineControllerFile(py::module_& m) {
  DefineDesignTypes(m);

  m.attr("CONTROLLER_FILE_FORMAT_VERSION") = kControllerFileFormatVersion;

  py::class_<ControllerProvenance> pv(m, "ControllerProvenance",
                                      "Where a controller file came from.");
  DefKeywordInit(pv);
  pv.def(py::init<>());
  AS_FIELD(pv, ControllerProvenance, activeseat_version);
  AS_FIELD(pv, ControllerProvenance, created_utc);
  AS_FIELD(pv, ControllerProvenance, params_file);
  AS_FIELD(pv, ControllerProvenance, note);

  py::class_<ControllerDesignSummary> ds(m, "ControllerDesignSummary",
                                         "Summary of the design run of a controller file.");
  DefKeywordInit(ds);
  ds.def(py::init<>());
  AS_FIELD(ds, ControllerDesignSummary, status);
  AS_FIELD(ds, ControllerDesignSummary, message);
  AS_FIELD(ds, ControllerDesignSummary, options);
  AS_FIELD(ds, ControllerDesignSummary, gamma_min);
  AS_FIELD(ds, ControllerDesignSummary, gamma_min_epsilon);
  AS_FIELD(ds, ControllerDesignSummary, second_pass_status);
  AS_FIELD(ds, ControllerDesignSummary, second_pass_gamma);
  AS_FIELD(ds, ControllerDesignSummary, second_pass_epsilon);
  AS_FIELD(ds, ControllerDesignSummary, target_gain);

  py::class_<CertificationLevelSummary> ls(m, "CertificationLevelSummary",
                                           "One Theorem 1 certification level of a file.");
  DefKeywordInit(ls);
  ls.def(py::init<>());
  AS_FIELD(ls, CertificationLevelSummary, status);
  AS_FIELD(ls, CertificationLevelSummary, message);
  AS_FIELD(ls, CertificationLevelSummary, gamma);
  AS_FIELD(ls, CertificationLevelSummary, tau_bar_s);
  AS_FIELD(ls, CertificationLevelSummary, vertex_count);
  AS_FIELD(ls, CertificationLevelSummary, with_constraints);

  py::class_<PosteriorSummary> ps(m, "PosteriorSummary",
                                  "Level 3: summary of the a posteriori checks.");
  DefKeywordInit(ps);
  ps.def(py::init<>());
  AS_FIELD(ps, PosteriorSummary, status);
  AS_FIELD(ps, PosteriorSummary, message);
  AS_FIELD(ps, PosteriorSummary, vertex_count);
  AS_FIELD(ps, PosteriorSummary, covered_count);
  AS_FIELD(ps, PosteriorSummary, tau_grid_points);
  AS_FIELD(ps, PosteriorSummary, all_stable);
  AS_FIELD(ps, PosteriorSummary, hinf_within_gamma);
  AS_FIELD(ps, PosteriorSummary, within_limits);
  AS_FIELD(ps, PosteriorSummary, all_converged);
  AS_FIELD(ps, PosteriorSummary, gamma);
  AS_FIELD(ps, PosteriorSummary, max_real);
  AS_FIELD(ps, PosteriorSummary, max_hinf_covered);
  AS_FIELD(ps, PosteriorSummary, max_hinf);
  AS_FIELD(ps, PosteriorSummary, max_u_peak_V);
  AS_FIELD(ps, PosteriorSummary, max_x_peak_m);
  AS_FIELD(ps, PosteriorSummary, u_max_V);
  AS_FIELD(ps, PosteriorSummary, x_max_m);

  py::class_<CertificateSummary> cs(
      m, "CertificateSummary",
      "What was proven about the gain. level3 is None unless the a posteriori checks were run "
      "(assign a PosteriorSummary or None to set or clear it).");
  DefKeywordInit(cs);
  cs.def(py::init<>());
  AS_FIELD(cs, CertificateSummary, highest_level);
  AS_FIELD(cs, CertificateSummary, level1);
  AS_FIELD(cs, CertificateSummary, level2);
  AS_FIELD(cs, CertificateSummary, level3);

  py::class_<ControllerFile> cf(m, "ControllerFile",
                                "Content of a controller file (schema: cpp/synthesis/"
                                "controller_file.hpp).");
  DefKeywordInit(cf);
  cf.def(py::init<>());
  AS_FIELD(cf, ControllerFile, format_version);
  AS_FIELD(cf, ControllerFile, provenance);
  AS_FIELD(cf, ControllerFile, controller);
  AS_FIELD(cf, ControllerFile, design_spec);
  AS_FIELD(cf, ControllerFile, design);
  AS_FIELD(cf, ControllerFile, certificate);

  m.def(
      "make_controller_file",
      [](const ControllerDesign& design, double sample_time_s,
         const PosteriorCheckResult* posterior) {
        return MakeControllerFile(design, sample_time_s, posterior);
      },
      py::arg("design"), py::arg("sample_time_s") = 0.002, py::arg("posterior") = py::none(),
      "The controller file of a design (with level 3 from `posterior`, a PosteriorCheckResult of "
      "the same gain, if given).");
  m.def("controller_file_to_toml", &ControllerFileToToml, py::arg("file"),
        "TOML text of a controller file (validated first).");
  m.def(
      "parse_controller_file",
      [](const std::string& text, const std::string& origin) {
        return ParseControllerFile(text, origin);
      },
      py::arg("text"), py::arg("origin") = "<string>",
      "Parse and validate a controller file; ValueError names the key.");
  m.def(
      "load_controller_file",
      [](const py::object& path) { return LoadControllerFile(FsPath(path)); }, py::arg("path"),
      "Read and validate a controller file (str or os.PathLike); ValueError names the key.");
  m.def(
      "save_controller_file",
      [](const ControllerFile& file, const py::object& path) {
        SaveControllerFile(file, FsPath(path));
      },
      py::arg("file"), py::arg("path"),
      "Write a controller file atomically (temporary file and rename).");
  m.def("validate_controller_file", py::overload_cast<const ControllerFile&>(&Validate),
        py::arg("file"), "Raise ValueError naming the first invalid key.");
}

}  // namespace activeseat::bindings
