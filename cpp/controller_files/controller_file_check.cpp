// Whether a controller file is coherent (Validate) and whether its certificate covers its law
// (CertificateDigest, CertificateMismatch, CertifiedLevel, SetCertificate).
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "common/config_error.hpp"
#include "controller_files/controller_file.hpp"
#include "controller_files/controller_file_schema.hpp"

namespace activeseat {

using namespace controller_file_schema;  // NOLINT: the schema of this file format

namespace {

// ---- Validation
// -----------------------------------------------------------------------------------

void RequireName(const std::string& field, const std::string& value,
                 const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (a == value) return;
  throw ConfigError(field, "= '" + value + "' (allowed: " + JoinNames(allowed) + ")");
}

void RequireEqual(const std::string& field, double value, const std::string& other_name,
                  double other) {
  if (!(value == other))
    throw ConfigError(field, "= " + FormatValue(value) + " (must equal " + other_name + " = " +
                                 FormatValue(other) +
                                 ": the certificate covers only the design's filter and ρ)");
}

void ValidateLevel(const std::string& s, const CertificationLevelSummary& l) {
  RequireName(s + ".status", l.status, SynthesisStatusNames());
  if (l.status == "feasible") {
    RequirePositive(s + ".gamma", l.gamma);
    RequireNonNegative(s + ".tau_bar_s", l.tau_bar_s);
  }
  if (l.vertex_count < 0)
    throw ConfigError(s + ".vertex_count",
                      "= " + std::to_string(l.vertex_count) + " (must be >= 0)");
}

void ValidatePosterior(const PosteriorSummary& p) {
  const std::string s = kLevel3;
  RequireName(s + ".status", p.status, PosteriorStatusNames());
  for (const auto& [name, v] : {std::pair<const char*, int>{"vertex_count", p.vertex_count},
                                {"covered_count", p.covered_count},
                                {"tau_grid_points", p.tau_grid_points}})
    if (v < 0) throw ConfigError(s + "." + name, "= " + std::to_string(v) + " (must be >= 0)");
  if (p.covered_count > p.vertex_count)
    throw ConfigError(s + ".covered_count",
                      "= " + std::to_string(p.covered_count) +
                          " (must be <= vertex_count = " + std::to_string(p.vertex_count) + ")");
}
CertificationLevelSummary Summarize(const CertificationResult& r) {
  CertificationLevelSummary l;
  l.status = SynthesisStatusName(r.status);
  l.message = r.message;
  l.gamma = r.gamma;
  l.tau_bar_s = r.tau_bar;
  l.vertex_count = r.vertex_count;
  l.with_constraints = r.with_constraints;
  return l;
}

}  // namespace

void Validate(const ControllerFile& f) {
  if (f.format_version != 1 && f.format_version != kControllerFileFormatVersion)
    throw ConfigError("format_version", "= " + std::to_string(f.format_version) +
                                            " (unsupported; this library reads versions 1 and " +
                                            std::to_string(kControllerFileFormatVersion) + ")");
  Prefixed("controller.", [&] { Validate(f.controller); });
  Prefixed("design_spec.", [&] { Validate(f.design_spec); });
  const auto& c = f.controller;
  const auto& s = f.design_spec;
  RequireEqual("controller.omega_c_rad_per_s", c.omega_c_rad_per_s, "design_spec.omega_c_rad_per_s",
               s.omega_c_rad_per_s);
  RequireEqual("controller.k1", c.k1, "design_spec.k1", s.k1);
  RequireEqual("controller.k2", c.k2, "design_spec.k2", s.k2);
  RequireEqual("controller.k3", c.k3, "design_spec.k3", s.k3);
  RequireEqual("controller.k4", c.k4, "design_spec.k4", s.k4);
  RequireEqual("controller.a_rho", c.a_rho, "design_spec.a_rho", s.a_rho);
  RequireEqual("controller.b_rho_m", c.b_rho_m, "design_spec.b_rho_m", s.b_rho_m);
  if (c.filter_variant != s.filter_variant)
    throw ConfigError("controller.filter_variant",
                      "= '" + EnumName(c.filter_variant) +
                          "' (must equal design_spec.filter_variant = '" +
                          EnumName(s.filter_variant) + "')");
  if (c.rho_form != s.rho_form)
    throw ConfigError("controller.rho_form", "= '" + EnumName(c.rho_form) +
                                                 "' (must equal design_spec.rho_form = '" +
                                                 EnumName(s.rho_form) + "')");
  const double u_max = UMax(s);
  if (!(c.u_max_V <= u_max * (1.0 + 1e-12)))
    throw ConfigError("controller.u_max_V",
                      "= " + FormatValue(c.u_max_V) +
                          " (must be <= design_spec F_max_N/k_u_envelope_N_per_V = " +
                          FormatValue(u_max) + ", the force limit of the certificate)");
  const auto& d = f.design;
  RequireName("design.status", d.status, SynthesisStatusNames());
  RequireName("design.second_pass_status", d.second_pass_status, SynthesisStatusNames());
  for (int i = 0; i < 4; ++i) {
    RequireFinite("design.target_gain[" + std::to_string(i) + "]", d.target_gain[i]);
    RequireFinite("design.target_gain_stroke[" + std::to_string(i) + "]", d.target_gain_stroke[i]);
  }
  Prefixed("design.options.", [&] { Validate(d.options); });
  if (d.options.mode == DesignMode::kScheduled) {
    const auto& o = d.options;
    if (c.gain_schedule != o.gain_schedule)
      throw ConfigError("controller.gain_schedule",
                        "= '" + EnumName(c.gain_schedule) +
                            "' (must equal design.options.gain_schedule = '" +
                            EnumName(o.gain_schedule) + "' of the scheduled design)");
    RequireEqual("controller.schedule_width_m", c.schedule_width_m,
                 "design.options.schedule_width_m", o.schedule_width_m);
    RequireEqual("controller.schedule_exponent", c.schedule_exponent,
                 "design.options.schedule_exponent", o.schedule_exponent);
    RequireEqual("controller.stopping_deceleration_m_per_s2", c.stopping_deceleration_m_per_s2,
                 "design.options.stopping_deceleration_m_per_s2", o.stopping_deceleration_m_per_s2);
  }
  const auto& cert = f.certificate;
  ValidateLevel("certificate.level1", cert.level1);
  ValidateLevel("certificate.level2", cert.level2);
  const int highest =
      cert.level1.status == "feasible" ? (cert.level2.status == "feasible" ? 2 : 1) : 0;
  if (cert.highest_level != highest)
    throw ConfigError("certificate.highest_level", "= " + std::to_string(cert.highest_level) +
                                                       " (the level statuses give " +
                                                       std::to_string(highest) + ")");
  if (cert.level3) ValidatePosterior(*cert.level3);
}

void SetCertificate(ControllerFile& f, const CertificationLevels& levels,
                    const PosteriorCheckResult* posterior) {
  f.certificate = CertificateSummary{};
  f.certificate.highest_level = levels.highest();
  f.certificate.level1 = Summarize(levels.level1);
  f.certificate.level2 = Summarize(levels.level2);
  if (posterior) {
    const auto& r = *posterior;
    PosteriorSummary p;
    p.status = PosteriorStatusName(r.status);
    p.message = r.message;
    p.vertex_count = static_cast<int>(r.vertices.size());
    p.covered_count = r.covered_count;
    p.tau_grid_points = static_cast<int>(r.tau_grid_s.size());
    p.all_stable = r.all_stable;
    p.hinf_within_gamma = r.hinf_within_gamma;
    p.within_limits = r.within_limits;
    p.all_converged = r.all_converged;
    p.gamma = r.gamma;
    p.max_real = r.max_real;
    p.max_hinf_covered = r.max_hinf_covered;
    p.max_hinf = r.max_hinf;
    p.max_u_peak_V = r.max_u_peak_V;
    p.max_x_peak_m = r.max_x_peak_m;
    p.u_max_V = r.u_max_V;
    p.x_max_m = r.x_max_m;
    f.certificate.level3 = p;
  }
  f.certificate.digest = CertificateDigest(f);
}

std::string CertificateDigest(const ControllerFile& file) {
  Writer w;
  ControllerFile f = file;
  VisitLaw(f.controller, w);
  VisitSpec(f.design_spec, w);
  std::string text;
  for (const auto& [section, lines] : w.sections) {
    text += "[" + section + "]\n";
    for (const auto& l : lines) text += l + "\n";
  }
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bit
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + hex;
}

std::string CertificateMismatch(const ControllerFile& file) {
  if (file.certificate.digest.empty())
    return file.format_version == 1
               ? "the file is format version 1, whose certificate is not bound to its gain "
                 "(no certificate.digest); re-certify it with `activeseat certify FILE`"
               : "the file has no certificate.digest (it was not written by a certification)";
  const std::string now = CertificateDigest(file);
  if (now != file.certificate.digest)
    return "certificate.digest = '" + file.certificate.digest +
           "' does not match the law and spec in the file ('" + now +
           "'): the gain, the schedule, the filters or the design spec were edited after "
           "certification";
  return "";
}

int CertifiedLevel(const ControllerFile& file) {
  return CertificateMismatch(file).empty() ? file.certificate.highest_level : 0;
}

}  // namespace activeseat
