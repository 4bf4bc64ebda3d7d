// Bindings for cpp/controller_files/controller_file: the controller file (TOML) struct and its
// make/write/parse/load/save functions. Bad files raise ValueError naming the key.
// The design types it consumes are bound in design_py.cpp (registered before this file).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "controller_files/controller_file.hpp"
#include "synthesis/controller_design.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

#define AS_FIELD(cls, T, f) cls.def_readwrite(#f, &T::f)
#define AS_RO(cls, T, f) cls.def_readonly(#f, &T::f)

// A str or os.PathLike as a path string.
std::string FsPath(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace

void DefineControllerFile(py::module_& m) {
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
  AS_FIELD(ds, ControllerDesignSummary, target_gain_stroke);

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
  AS_FIELD(cs, CertificateSummary, digest);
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
  m.def(
      "set_certificate",
      [](ControllerFile& f, const CertificationLevels& levels,
         const PosteriorCheckResult* posterior) { SetCertificate(f, levels, posterior); },
      py::arg("file"), py::arg("levels"), py::arg("posterior") = py::none(),
      "Replace the certificate section of `file` and bind it to its current law (digest).");
  m.def("certificate_digest", &CertificateDigest, py::arg("file"),
        "The digest that binds a certificate to the law and spec of `file`.");
  m.def("certificate_mismatch", &CertificateMismatch, py::arg("file"),
        "Why the certificate of `file` does not cover its law ('' if it does).");
  m.def("certified_level", &CertifiedLevel, py::arg("file"),
        "certificate.highest_level if the certificate is bound to the law, else 0.");
  m.def("validate_controller_file", py::overload_cast<const ControllerFile&>(&Validate),
        py::arg("file"), "Raise ValueError naming the first invalid key.");
}

}  // namespace activeseat::bindings
