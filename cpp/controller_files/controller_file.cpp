#include "controller_files/controller_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "common/regular_file.hpp"
#include "common/utc_time.hpp"
#include "common/version.hpp"
#include "controller_files/controller_file_schema.hpp"

namespace activeseat {

AdaptiveWeightedConfig AdaptiveWeightedConfigFromSpec(const DesignSpec& spec,
                                                      const std::array<double, 4>& K,
                                                      double sample_time_s) {
  Validate(spec);
  AdaptiveWeightedConfig c;
  c.K = K;
  c.sample_time_s = sample_time_s;
  c.omega_c_rad_per_s = spec.omega_c_rad_per_s;
  c.k1 = spec.k1;
  c.k2 = spec.k2;
  c.k3 = spec.k3;
  c.k4 = spec.k4;
  c.filter_variant = spec.filter_variant;
  c.rho_form = spec.rho_form;
  c.a_rho = spec.a_rho;
  c.b_rho_m = spec.b_rho_m;
  c.u_max_V = UMax(spec);
  Validate(c);
  return c;
}
using namespace controller_file_schema;  // NOLINT: the schema of this file format

namespace {

std::string Dotted(const std::string& section, const std::string& key) {
  return section.empty() ? key : section + "." + key;
}

std::string NodeText(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](const auto& x) { os << x; });
  std::string s = os.str();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

const char* NodeTypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

bool IsMetaKey(const std::string& k) { return k == "unit" || k == "source" || k == "note"; }

// ---- Reader
// ---------------------------------------------------------------------------------------

struct Reader {
  const toml::table& root;
  std::string origin;

  std::string Path(const std::string& s, const std::string& k) const {
    return origin + ": " + Dotted(s, k);
  }
  const toml::table* Section(const std::string& section) const {
    if (section.empty()) return &root;
    const toml::table* t = &root;
    std::size_t start = 0;
    while (t && start <= section.size()) {
      const std::size_t dot = section.find('.', start);
      const std::string part =
          section.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      const toml::node* n = t->get(part);
      t = n ? n->as_table() : nullptr;
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    return t;
  }
  // The raw node of a key (nullptr if absent; an error if absent and required).
  const toml::node* Raw(const std::string& s, const std::string& k, bool optional) const {
    const toml::table* t = Section(s);
    const toml::node* n = t ? t->get(k) : nullptr;
    if (!n && !optional) throw ConfigError(Path(s, k), "missing required key");
    return n;
  }
  // The value node, unwrapping a {value, unit, source, note} table.
  const toml::node* Find(const std::string& s, const std::string& k, bool optional) const {
    const toml::node* n = Raw(s, k, optional);
    if (n && n->is_table()) {
      const toml::table& vt = *n->as_table();
      for (const auto& [key, _] : vt) {
        const std::string ks(key.str());
        if (ks != "value" && !IsMetaKey(ks))
          throw ConfigError(Path(s, k),
                            "unknown key '" + ks + "' (allowed: value, unit, source, note)");
      }
      n = vt.get("value");
      if (!n) throw ConfigError(Path(s, k), "table without 'value'");
    }
    return n;
  }
  [[noreturn]] void TypeError(const std::string& path, const toml::node& n,
                              const char* want) const {
    throw ConfigError(path,
                      "= " + NodeText(n) + " (expected " + want + ", got " + NodeTypeName(n) + ")");
  }
  double Number(const std::string& path, const toml::node& n) const {
    if (!n.is_number()) TypeError(path, n, "a number");
    return n.is_integer() ? static_cast<double>(n.as_integer()->get())
                          : n.as_floating_point()->get();
  }

  void operator()(const char* s, const char* k, double& out, bool opt) const {
    if (const toml::node* n = Find(s, k, opt)) out = Number(Path(s, k), *n);
  }
  void operator()(const char* s, const char* k, std::optional<double>& out, bool opt) const {
    out.reset();
    if (const toml::node* n = Find(s, k, opt)) out = Number(Path(s, k), *n);
  }
  void operator()(const char* s, const char* k, int& out, bool opt) const {
    const toml::node* n = Find(s, k, opt);
    if (!n) return;
    if (!n->is_integer()) TypeError(Path(s, k), *n, "an integer");
    const int64_t v = n->as_integer()->get();
    if (v < -2147483647 || v > 2147483647)
      throw ConfigError(Path(s, k), "= " + std::to_string(v) + " (out of range)");
    out = static_cast<int>(v);
  }
  void operator()(const char* s, const char* k, bool& out, bool opt) const {
    const toml::node* n = Find(s, k, opt);
    if (!n) return;
    if (!n->is_boolean()) TypeError(Path(s, k), *n, "true or false");
    out = n->as_boolean()->get();
  }
  void operator()(const char* s, const char* k, std::string& out, bool opt) const {
    const toml::node* n = Find(s, k, opt);
    if (!n) return;
    if (!n->is_string()) TypeError(Path(s, k), *n, "a string");
    out = n->as_string()->get();
  }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void operator()(const char* s, const char* k, E& out, bool opt) const {
    const toml::node* n = Find(s, k, opt);
    if (!n) return;
    const auto& table = Table(static_cast<E*>(nullptr));
    std::vector<std::string> names;
    for (const auto& [name, _] : table) names.push_back(name);
    if (!n->is_string()) TypeError(Path(s, k), *n, ("one of " + JoinNames(names)).c_str());
    const std::string v = n->as_string()->get();
    for (const auto& [name, e] : table) {
      if (name == v) {
        out = e;
        return;
      }
    }
    throw ConfigError(Path(s, k), "= '" + v + "' (allowed: " + JoinNames(names) + ")");
  }
  std::vector<double> Array(const char* s, const char* k, bool opt, bool* present) const {
    const toml::node* n = Find(s, k, opt);
    *present = n != nullptr;
    std::vector<double> out;
    if (!n) return out;
    if (!n->is_array()) TypeError(Path(s, k), *n, "an array of numbers");
    const toml::array& a = *n->as_array();
    for (std::size_t i = 0; i < a.size(); ++i)
      out.push_back(Number(Path(s, k) + "[" + std::to_string(i) + "]", a[i]));
    return out;
  }
  void operator()(const char* s, const char* k, std::vector<double>& out, bool opt) const {
    bool present = false;
    std::vector<double> v = Array(s, k, opt, &present);
    if (present) out = std::move(v);
  }
  template <std::size_t N>
  void operator()(const char* s, const char* k, std::array<double, N>& out, bool opt) const {
    bool present = false;
    const std::vector<double> v = Array(s, k, opt, &present);
    if (!present) return;
    if (v.size() != N)
      throw ConfigError(Path(s, k), "has " + std::to_string(v.size()) + " entries (expected " +
                                        std::to_string(N) + ")");
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
  }
  void operator()(const char* s, const char* k, Interval& out, bool opt) const {
    const toml::node* n = Raw(s, k, opt);
    if (!n) return;
    const std::string path = Path(s, k);
    if (!n->is_table()) TypeError(path, *n, "a table { min = ..., max = ... }");
    const toml::table& t = *n->as_table();
    for (const auto& [key, _] : t) {
      const std::string ks(key.str());
      if (ks != "min" && ks != "max" && !IsMetaKey(ks))
        throw ConfigError(path + "." + ks, "unknown key (allowed: min, max, unit, source, note)");
    }
    for (const char* bound : {"min", "max"}) {
      const toml::node* b = t.get(bound);
      if (!b) throw ConfigError(path + "." + bound, "missing required key");
      (std::string(bound) == "min" ? out.min : out.max) = Number(path + "." + bound, *b);
    }
  }
};

// ---- Writer
// ---------------------------------------------------------------------------------------

// ---- Unknown keys
// ---------------------------------------------------------------------------------

struct Schema {
  std::map<std::string, std::set<std::string>> keys;  // section -> keys
  std::set<std::string> sections;                     // every table path, with parents
};

const Schema& FileSchema() {
  static const Schema schema = [] {
    Schema sc;
    auto add = [&](const char* s, const char* k, auto&, bool) {
      sc.keys[s].insert(k);
      std::string sec = s;
      while (!sec.empty()) {
        sc.sections.insert(sec);
        const auto dot = sec.rfind('.');
        sec = dot == std::string::npos ? "" : sec.substr(0, dot);
      }
    };
    ControllerFile f;
    VisitFields(f, add);
    PosteriorSummary p;
    VisitPosterior(p, add);
    return sc;
  }();
  return schema;
}

void CheckUnknownKeys(const toml::table& t, const std::string& path, const std::string& origin) {
  const Schema& sc = FileSchema();
  const auto kit = sc.keys.find(path);
  for (const auto& [key, node] : t) {
    const std::string ks(key.str());
    const std::string full = Dotted(path, ks);
    if (sc.sections.count(full)) {
      const toml::table* sub = node.as_table();
      if (!sub) throw ConfigError(origin + ": " + full, "expected a table [" + full + "]");
      CheckUnknownKeys(*sub, full, origin);
    } else if (kit == sc.keys.end() || !kit->second.count(ks)) {
      throw ConfigError(origin + ": " + full, "unknown key or section");
    }
  }
}

std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string Header(const ControllerFile& f) {
  auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.6g", v);
    return std::string(b);
  };
  const auto& c = f.controller;
  const auto& d = f.design;
  const auto& cert = f.certificate;
  std::string h;
  h += "# activeseat controller file, format version " + std::to_string(f.format_version) +
       " (schema: cpp/controller_files/controller_file.hpp).\n";
  h += "# Written by activeseat " +
       (f.provenance.activeseat_version.empty() ? std::string("(unknown version)")
                                                : f.provenance.activeseat_version) +
       (f.provenance.created_utc.empty() ? "" : " at " + f.provenance.created_utc) +
       (f.provenance.params_file.empty() ? "" : " for plant " + f.provenance.params_file) + ".\n";
  if (!f.provenance.note.empty()) h += "# Note: " + OneLine(f.provenance.note) + "\n";
  h += "#\n# Control law u = sat(K·[x, ẋ, x3, x4]) at T_s = " + g(c.sample_time_s) + " s, |u| ≤ " +
       g(c.u_max_V) + " V:\n#   K = [" + g(c.K[0]) + " V/m, " + g(c.K[1]) + " V·s/m, " + g(c.K[2]) +
       " V·s²/m, " + g(c.K[3]) + " V/m]\n";
  if (c.gain_schedule != GainSchedule::kConstant)
    h += "#   scheduled: K(σ) = σ·K + (1 − σ)·K_stroke, K_stroke = [" + g(c.K_stroke[0]) + ", " +
         g(c.K_stroke[1]) + ", " + g(c.K_stroke[2]) + ", " + g(c.K_stroke[3]) +
         "], σ = exp(−(|s|/" + g(c.schedule_width_m) + " m)^" + g(c.schedule_exponent) +
         "), s = " + EnumName(c.gain_schedule) +
         (c.gain_schedule == GainSchedule::kStoppingPoint
              ? " x + ẋ|ẋ|/(2·" + g(c.stopping_deceleration_m_per_s2) + " m/s²)"
              : std::string()) +
         "\n";
  h += "#   filter variant " + EnumName(c.filter_variant) + ", ω_c = " + g(c.omega_c_rad_per_s) +
       " rad/s, ρ " + (c.adaptive_rho ? "adaptive" : "fixed at " + g(c.fixed_rho)) + " (" +
       EnumName(c.rho_form) + ", a_ρ = " + g(c.a_rho) + ", b_ρ = " + g(c.b_rho_m) + " m)\n";
  h += "# Design: mode " + EnumName(d.options.mode) + ", status " + d.status +
       ", γ_min = " + g(d.gamma_min) + " (ε = " + g(d.gamma_min_epsilon) + ")";
  if (d.second_pass_status != "not_run")
    h += ", second pass γ = " + g(d.second_pass_gamma) + " (ε = " + g(d.second_pass_epsilon) +
         ", " + d.second_pass_status + ")";
  h += "; τ̄ = " + g(f.design_spec.tau_bar_s) + " s.\n";
  h += "# Certification (never more than was proven): highest level " +
       std::to_string(cert.highest_level) +
       (cert.digest.empty() ? ", NOT bound to this law (no digest)" : ", digest " + cert.digest) +
       ".\n";
  auto level = [&](const char* name, const CertificationLevelSummary& l) {
    h += std::string("#   ") + name + ": " + l.status;
    if (l.status != "not_run")
      h += ", γ = " + g(l.gamma) + ", τ̄ = " + g(l.tau_bar_s) + " s, " +
           std::to_string(l.vertex_count) + " vertices";
    h += "\n";
  };
  level("level 1 (ρ-robust, Theorem 1)", cert.level1);
  level("level 2 (box-robust, Theorem 1)", cert.level2);
  if (cert.level3) {
    const auto& p = *cert.level3;
    h += "#   level 3 (a posteriori, frozen vertices): " + p.status + ", " +
         std::to_string(p.vertex_count) + " vertices, " +
         (p.all_stable ? "all stable" : "NOT all stable") + ", max H∞ = " + g(p.max_hinf) +
         ", peak |u| = " + g(p.max_u_peak_V) + " V, peak |x| = " + g(p.max_x_peak_m) + " m\n";
  } else {
    h += "#   level 3 (a posteriori, frozen vertices): not run\n";
  }
  return h;
}

}  // namespace

ControllerFile MakeControllerFile(const ControllerDesign& design, double sample_time_s,
                                  const PosteriorCheckResult* posterior) {
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(design.K(i)))
      throw ConfigError("design.K[" + std::to_string(i) + "]",
                        "= " + FormatValue(design.K(i)) + " (no gain was synthesised; status " +
                            SynthesisStatusName(design.status) + ": " + design.message + ")");
  ControllerFile f;
  f.provenance.activeseat_version = Version();
  f.provenance.created_utc = UtcNowIso(/*milliseconds=*/false);
  const std::array<double, 4> K = {design.K(0), design.K(1), design.K(2), design.K(3)};
  f.controller = AdaptiveWeightedConfigFromSpec(design.spec, K, sample_time_s);
  if (design.scheduled()) {
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(design.K_stroke(i)))
        throw ConfigError("design.K_stroke[" + std::to_string(i) + "]",
                          "= " + FormatValue(design.K_stroke(i)) + " (no gain was synthesised)");
      f.controller.K_stroke[i] = design.K_stroke(i);
      f.design.target_gain_stroke[i] = design.target_gain_stroke(i);
    }
    f.controller.gain_schedule = design.options.gain_schedule;
    f.controller.schedule_width_m = design.options.schedule_width_m;
    f.controller.schedule_exponent = design.options.schedule_exponent;
    f.controller.stopping_deceleration_m_per_s2 = design.options.stopping_deceleration_m_per_s2;
    Prefixed("controller.", [&] { Validate(f.controller); });
  }
  f.design_spec = design.spec;
  auto& d = f.design;
  d.status = SynthesisStatusName(design.status);
  d.message = design.message;
  d.options = design.options;
  d.gamma_min = design.gamma_min.gamma;
  d.gamma_min_epsilon = design.gamma_min.epsilon;
  d.second_pass_status = SynthesisStatusName(design.second_pass.status);
  d.second_pass_gamma = design.second_pass.gamma;
  d.second_pass_epsilon = design.second_pass.epsilon;
  for (int i = 0; i < 4; ++i) d.target_gain[i] = design.target_gain(i);
  if (posterior && !(posterior->K == design.K))
    throw ConfigError("posterior.K", "(the a posteriori checks were run for another gain)");
  SetCertificate(f, design.certification, posterior);
  Validate(f);
  return f;
}

std::string ControllerFileToToml(const ControllerFile& in) {
  Validate(in);
  // Always written as the current version (a version-1 file read in is upgraded; its missing
  // digest keeps it uncertified).
  ControllerFile file = in;
  file.format_version = kControllerFileFormatVersion;
  Writer w;
  VisitFields(file, w);
  if (file.certificate.level3) VisitPosterior(*file.certificate.level3, w);
  std::string out = Header(file);
  for (const auto& [section, lines] : w.sections) {
    if (!section.empty())
      out += "\n[" + section + "]\n";
    else
      out += "\n";
    for (const auto& l : lines) out += l + "\n";
  }
  return out;
}

ControllerFile ParseControllerFile(std::string_view toml_text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << e.description() << " (line " << e.source().begin.line << ")";
    throw ConfigError(origin, os.str());
  }
  // The version first: a file of another version is reported as such, not as unknown keys.
  ControllerFile f;
  Reader reader{root, origin};
  reader("", "format_version", f.format_version, false);
  if (f.format_version != 1 && f.format_version != kControllerFileFormatVersion)
    throw ConfigError(origin + ": format_version",
                      "= " + std::to_string(f.format_version) +
                          " (unsupported; this library reads versions 1 and " +
                          std::to_string(kControllerFileFormatVersion) + ")");
  CheckUnknownKeys(root, "", origin);
  if (f.format_version == 1)
    for (const std::string& key : Version2Keys()) {
      const auto dot = key.rfind('.');
      if (reader.Section(key.substr(0, dot)) &&
          reader.Section(key.substr(0, dot))->get(key.substr(dot + 1)))
        throw ConfigError(origin + ": " + key,
                          "(a format_version 2 key; this file says format_version = 1)");
    }
  VisitFields(f, reader);
  if (reader.Section(kLevel3)) {
    PosteriorSummary p;
    VisitPosterior(p, reader);
    f.certificate.level3 = p;
  }
  Prefixed(origin + ": ", [&] { Validate(f); });
  return f;
}

ControllerFile LoadControllerFile(const std::string& path) {
  return ParseControllerFile(ReadRegularFile(path, "controller file"), path);
}

void SaveControllerFile(const ControllerFile& file, const std::string& path) {
  const std::string text = ControllerFileToToml(file);  // validates before touching the disk
  std::string tmpl = path + ".tmp.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) {
    const int err = errno;
    throw IoError(path, std::string("cannot create temporary file: ") + std::strerror(err), path,
                  err);
  }
  const std::string tmp(name.data());
  auto fail = [&](const char* what) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw IoError(path, std::string(what) + ": " + std::strerror(err), path, err);
  };
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write temporary file");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, 0644) != 0) fail("cannot set permissions");
  if (::fsync(fd) != 0) fail("cannot sync temporary file");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(path, std::string("cannot close temporary file: ") + std::strerror(err), path,
                  err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(path,
                  std::string("cannot rename temporary file into place: ") + std::strerror(err),
                  path, err);
  }
}

}  // namespace activeseat
