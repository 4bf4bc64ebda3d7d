// Bindings for cpp/controller_files/controller_file: the controller file (TOML) struct and its
// make/write/parse/load/save functions. Bad files raise ValueError naming the key.
// The design and posterior types it consumes are bound by the synthesis files (defined before).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "binding_util.hpp"
#include "controller_files/controller_file.hpp"
#include "synthesis/controller_design.hpp"

namespace py = pybind11;

namespace activeseat::bindings {

namespace {

// A str or os.PathLike as a path string.
std::string FsPath(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace

void DefineControllerFile(py::module_& m) {
  m.attr("CONTROLLER_FILE_FORMAT_VERSION") = kControllerFileFormatVersion;

  Struct<ControllerProvenance> pv(m, "ControllerProvenance", "Where a controller file came from.");
  pv.keyword_init();
  pv.def(py::init<>());
  pv.field("activeseat_version", &ControllerProvenance::activeseat_version,
           "library version that made the file (\"\" if unknown)");
  pv.field("created_utc", &ControllerProvenance::created_utc,
           "ISO 8601 UTC creation time, e.g. \"2026-12-13T14:00:00Z\"");
  pv.field("params_file", &ControllerProvenance::params_file,
           "plant parameter file of the design (\"\" if not given)");
  pv.field("note", &ControllerProvenance::note, "free text");

  Struct<ControllerDesignSummary> ds(m, "ControllerDesignSummary",
                                     "Summary of the design run of a controller file.");
  ds.keyword_init();
  ds.def(py::init<>());
  ds.field("status", &ControllerDesignSummary::status,
           "SynthesisStatusName of ControllerDesign::status");
  ds.field("message", &ControllerDesignSummary::message, "ControllerDesign::message");
  ds.field("options", &ControllerDesignSummary::options,
           "the options of the run (mode, δ, target, ...)");
  ds.field("gamma_min", &ControllerDesignSummary::gamma_min, "γ_min of pass 1 [-]");
  ds.field("gamma_min_epsilon", &ControllerDesignSummary::gamma_min_epsilon, "ε at γ_min [-]");
  ds.field("second_pass_status", &ControllerDesignSummary::second_pass_status,
           "SynthesisStatusName of pass 2");
  ds.field("second_pass_gamma", &ControllerDesignSummary::second_pass_gamma,
           "γ of pass 2, (1 + δ)·γ_min [-]");
  ds.field("second_pass_epsilon", &ControllerDesignSummary::second_pass_epsilon, "ε of pass 2 [-]");
  ds.field("target_gain", &ControllerDesignSummary::target_gain, "K_t [V/m, V·s/m, V·s²/m, V/m]");
  ds.field("target_gain_stroke", &ControllerDesignSummary::target_gain_stroke,
           "The σ = 0 target of mode scheduled (zeros otherwise) [V/m, V·s/m, V·s²/m, V/m].");

  Struct<CertificationLevelSummary> ls(m, "CertificationLevelSummary",
                                       "One Theorem 1 certification level of a file.");
  ls.keyword_init();
  ls.def(py::init<>());
  ls.field("status", &CertificationLevelSummary::status,
           "SynthesisStatusName; \"feasible\" = certified");
  ls.field("message", &CertificationLevelSummary::message, "why the level has its status");
  ls.field("gamma", &CertificationLevelSummary::gamma, "certified (or tested) γ [-]");
  ls.field("tau_bar_s", &CertificationLevelSummary::tau_bar_s, "τ̄ of the certificate [s]");
  ls.field("vertex_count", &CertificationLevelSummary::vertex_count,
           "vertices of the certified box");
  ls.field("with_constraints", &CertificationLevelSummary::with_constraints,
           "whether (16) (|u| ≤ u_max, |x| ≤ x_max) was imposed");

  Struct<PosteriorSummary> ps(m, "PosteriorSummary",
                              "Level 3: summary of the a posteriori checks.");
  ps.keyword_init();
  ps.def(py::init<>());
  ps.field("status", &PosteriorSummary::status, "PosteriorStatusName");
  ps.field("message", &PosteriorSummary::message, "PosteriorCheckResult::message");
  ps.field("vertex_count", &PosteriorSummary::vertex_count, "vertices checked");
  ps.field("covered_count", &PosteriorSummary::covered_count,
           "vertices covered by the certificate");
  ps.field("tau_grid_points", &PosteriorSummary::tau_grid_points, "delays of the τ grid");
  ps.field("all_stable", &PosteriorSummary::all_stable, "every vertex stable on the τ grid");
  ps.field("hinf_within_gamma", &PosteriorSummary::hinf_within_gamma,
           "‖T_zw̃‖∞ ≤ γ at every covered vertex");
  ps.field("within_limits", &PosteriorSummary::within_limits,
           "every vertex within u_max and x_max");
  ps.field("all_converged", &PosteriorSummary::all_converged,
           "every root and peak computation converged");
  ps.field("gamma", &PosteriorSummary::gamma, "γ compared with (nan: none)");
  ps.field("max_real", &PosteriorSummary::max_real, "worst rightmost root real part [1/s]");
  ps.field("max_hinf_covered", &PosteriorSummary::max_hinf_covered,
           "max ‖T_zw̃‖∞ over covered vertices [-]");
  ps.field("max_hinf", &PosteriorSummary::max_hinf, "max ‖T_zw̃‖∞ over all vertices [-]");
  ps.field("max_u_peak_V", &PosteriorSummary::max_u_peak_V, "worst-case peak |u| [V]");
  ps.field("max_x_peak_m", &PosteriorSummary::max_x_peak_m, "worst-case peak |x| [m]");
  ps.field("u_max_V", &PosteriorSummary::u_max_V, "command bound u_max [V]");
  ps.field("x_max_m", &PosteriorSummary::x_max_m, "stroke bound x_max [m]");

  Struct<CertificateSummary> cs(
      m, "CertificateSummary",
      "What was proven about the gain. level3 is None unless the a posteriori checks were run "
      "(assign a PosteriorSummary or None to set or clear it).");
  cs.keyword_init();
  cs.def(py::init<>());
  cs.field("highest_level", &CertificateSummary::highest_level,
           "CertificationLevels::highest(): 0, 1 or 2");
  cs.field("digest", &CertificateSummary::digest,
           "CertificateDigest of the law and spec the levels were proven for (\"\" in version-1 "
           "files).");
  cs.field("level1", &CertificateSummary::level1, "level 1: Theorem 1 over the ρ-robust box");
  cs.field("level2", &CertificateSummary::level2, "level 2: Theorem 1 over the full box");
  cs.field("level3", &CertificateSummary::level3, "present iff the a posteriori checks were run");

  Struct<ControllerFile> cf(m, "ControllerFile",
                            "Content of a controller file (schema: cpp/synthesis/"
                            "controller_file.hpp).");
  cf.keyword_init();
  cf.def(py::init<>());
  cf.field("format_version", &ControllerFile::format_version, "schema version of the file");
  cf.field("provenance", &ControllerFile::provenance, "where the file came from");
  cf.field("controller", &ControllerFile::controller, "the runtime configuration");
  cf.field("design_spec", &ControllerFile::design_spec, "the spec the gain was synthesised on");
  cf.field("design", &ControllerFile::design, "summary of the design run");
  cf.field("certificate", &ControllerFile::certificate, "what was proven about the gain");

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
