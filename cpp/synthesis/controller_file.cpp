#include "synthesis/controller_file.hpp"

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
#include "common/regular_file.hpp"
#include "common/version.hpp"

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
namespace {

// ---- Enum <-> string tables ---------------------------------------------------------------------

template <class E>
using EnumTable = std::vector<std::pair<std::string, E>>;

const EnumTable<FilterVariant>& Table(FilterVariant*) {
  static const EnumTable<FilterVariant> t = {{"A", FilterVariant::kA}, {"B", FilterVariant::kB}};
  return t;
}
const EnumTable<RhoForm>& Table(RhoForm*) {
  static const EnumTable<RhoForm> t = {{"gaussian", RhoForm::kGaussian},
                                       {"rational", RhoForm::kRational}};
  return t;
}
const EnumTable<RhoInterval>& Table(RhoInterval*) {
  static const EnumTable<RhoInterval> t = {{"global", RhoInterval::kGlobal},
                                           {"within_stroke", RhoInterval::kWithinStroke}};
  return t;
}
const EnumTable<AccelerationSource>& Table(AccelerationSource*) {
  static const EnumTable<AccelerationSource> t = {{"driver", AccelerationSource::kDriver},
                                                  {"seat", AccelerationSource::kSeat}};
  return t;
}
const EnumTable<DesignMode>& Table(DesignMode*) {
  static const EnumTable<DesignMode> t = {
      {DesignModeName(DesignMode::kGammaOptimal), DesignMode::kGammaOptimal},
      {DesignModeName(DesignMode::kIsolation), DesignMode::kIsolation},
      {DesignModeName(DesignMode::kMinimumGain), DesignMode::kMinimumGain},
      {DesignModeName(DesignMode::kScheduled), DesignMode::kScheduled}};
  return t;
}
const EnumTable<GainSchedule>& Table(GainSchedule*) {
  static const EnumTable<GainSchedule> t = {{"constant", GainSchedule::kConstant},
                                            {"stopping_point", GainSchedule::kStoppingPoint},
                                            {"deformation", GainSchedule::kDeformation}};
  return t;
}

template <class E>
std::string EnumName(E e) {
  for (const auto& [k, v] : Table(static_cast<E*>(nullptr)))
    if (v == e) return k;
  throw ConfigError("enum", "= " + std::to_string(static_cast<int>(e)) + " (not a valid value)");
}

const std::vector<std::string>& SynthesisStatusNames() {
  static const std::vector<std::string> v = {
      SynthesisStatusName(SynthesisStatus::kNotRun),
      SynthesisStatusName(SynthesisStatus::kFeasible),
      SynthesisStatusName(SynthesisStatus::kInfeasible),
      SynthesisStatusName(SynthesisStatus::kNumericalTrouble)};
  return v;
}
const std::vector<std::string>& PosteriorStatusNames() {
  static const std::vector<std::string> v = {PosteriorStatusName(PosteriorStatus::kNotRun),
                                             PosteriorStatusName(PosteriorStatus::kPassed),
                                             PosteriorStatusName(PosteriorStatus::kFailed),
                                             PosteriorStatusName(PosteriorStatus::kNotConverged)};
  return v;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// ---- The one field list: parsing, writing and unknown-key detection -----------------------------
// v(section, key, field, optional). Sections are dotted TOML table paths ("" = root).

constexpr bool kOptional = true;

// The [controller] fields that shape the law (the certificate digest covers them).
template <class C, class V>
void VisitLaw(C& c, V&& v) {
  const char* s = "controller";
  v(s, "K", c.K, false);
  v(s, "sample_time_s", c.sample_time_s, false);
  v(s, "omega_c_rad_per_s", c.omega_c_rad_per_s, false);
  v(s, "k1", c.k1, false);
  v(s, "k2", c.k2, false);
  v(s, "k3", c.k3, false);
  v(s, "k4", c.k4, false);
  v(s, "filter_variant", c.filter_variant, false);
  v(s, "rho_form", c.rho_form, false);
  v(s, "a_rho", c.a_rho, false);
  v(s, "b_rho_m", c.b_rho_m, false);
  v(s, "adaptive_rho", c.adaptive_rho, false);
  v(s, "fixed_rho", c.fixed_rho, false);
  v(s, "u_max_V", c.u_max_V, false);
  v(s, "gain_schedule", c.gain_schedule, kOptional);
  v(s, "K_stroke", c.K_stroke, kOptional);
  v(s, "schedule_width_m", c.schedule_width_m, kOptional);
  v(s, "schedule_exponent", c.schedule_exponent, kOptional);
  v(s, "stopping_deceleration_m_per_s2", c.stopping_deceleration_m_per_s2, kOptional);
}

// The keys a version-1 file does not have.
const std::set<std::string>& Version2Keys() {
  static const std::set<std::string> k = {"controller.gain_schedule",
                                          "controller.K_stroke",
                                          "controller.schedule_width_m",
                                          "controller.schedule_exponent",
                                          "controller.stopping_deceleration_m_per_s2",
                                          "design.target_gain_stroke",
                                          "design.options.stroke_stiffness_N_per_m",
                                          "design.options.stroke_damping_N_s_per_m",
                                          "design.options.comfort_target_weight",
                                          "design.options.gain_schedule",
                                          "design.options.schedule_width_m",
                                          "design.options.schedule_exponent",
                                          "design.options.stopping_deceleration_m_per_s2",
                                          "certificate.digest"};
  return k;
}

template <class C, class V>
void VisitConfig(C& c, V&& v) {
  const char* s = "controller";
  v(s, "K", c.K, false);
  v(s, "sample_time_s", c.sample_time_s, false);
  v(s, "omega_c_rad_per_s", c.omega_c_rad_per_s, false);
  v(s, "k1", c.k1, false);
  v(s, "k2", c.k2, false);
  v(s, "k3", c.k3, false);
  v(s, "k4", c.k4, false);
  v(s, "filter_variant", c.filter_variant, false);
  v(s, "rho_form", c.rho_form, false);
  v(s, "a_rho", c.a_rho, false);
  v(s, "b_rho_m", c.b_rho_m, false);
  v(s, "adaptive_rho", c.adaptive_rho, false);
  v(s, "fixed_rho", c.fixed_rho, false);
  v(s, "rate_filter_hz", c.rate_filter_hz, false);
  v(s, "acceleration_source", c.acceleration_source, false);
  v(s, "friction_compensation_V", c.friction_compensation_V, true);
  v(s, "friction_compensation_velocity_m_per_s", c.friction_compensation_velocity_m_per_s, true);
  v(s, "u_max_V", c.u_max_V, false);
  v(s, "slew_rate_V_per_s", c.slew_rate_V_per_s, false);
  v(s, "enable_ramp_s", c.enable_ramp_s, false);
  v(s, "start_enabled", c.start_enabled, false);
  v(s, "gain_schedule", c.gain_schedule, kOptional);
  v(s, "K_stroke", c.K_stroke, kOptional);
  v(s, "schedule_width_m", c.schedule_width_m, kOptional);
  v(s, "schedule_exponent", c.schedule_exponent, kOptional);
  v(s, "stopping_deceleration_m_per_s2", c.stopping_deceleration_m_per_s2, kOptional);
}

template <class D, class V>
void VisitSpec(D& d, V&& v) {
  const char* s = "design_spec";
  v(s, "omega_c_rad_per_s", d.omega_c_rad_per_s, false);
  v(s, "k1", d.k1, false);
  v(s, "k2", d.k2, false);
  v(s, "k3", d.k3, false);
  v(s, "k4", d.k4, false);
  v(s, "filter_variant", d.filter_variant, false);
  v(s, "a_rho", d.a_rho, false);
  v(s, "b_rho_m", d.b_rho_m, false);
  v(s, "rho_form", d.rho_form, false);
  v(s, "rho_interval", d.rho_interval, false);
  v(s, "tau_bar_s", d.tau_bar_s, false);
  v(s, "w_max", d.w_max, false);
  v(s, "epsilon_grid", d.epsilon_grid, false);
  v(s, "x_max_m", d.x_max_m, false);
  v(s, "F_max_N", d.F_max_N, false);
  v(s, "k_u_envelope_N_per_V", d.k_u_envelope_N_per_V, false);
  v(s, "m_s_kg", d.m_s_kg, false);
  v(s, "m_d_kg", d.m_d_kg, false);
  v(s, "k_s_N_per_m", d.k_s_N_per_m, false);
  v(s, "c_s_N_s_per_m", d.c_s_N_s_per_m, false);
  v(s, "k_u_N_per_V", d.k_u_N_per_V, false);
  v(s, "r_u", d.r_u, kOptional);
  v(s, "state_scaling", d.state_scaling, false);
  v(s, "disturbance_scaling", d.disturbance_scaling, false);
}

template <class L, class V>
void VisitLevel(const char* s, L& l, V&& v) {
  v(s, "status", l.status, false);
  v(s, "message", l.message, false);
  v(s, "gamma", l.gamma, false);
  v(s, "tau_bar_s", l.tau_bar_s, false);
  v(s, "vertex_count", l.vertex_count, false);
  v(s, "with_constraints", l.with_constraints, false);
}

constexpr const char* kLevel3 = "certificate.level3";

template <class P, class V>
void VisitPosterior(P& p, V&& v) {
  const char* s = kLevel3;
  v(s, "status", p.status, false);
  v(s, "message", p.message, false);
  v(s, "vertex_count", p.vertex_count, false);
  v(s, "covered_count", p.covered_count, false);
  v(s, "tau_grid_points", p.tau_grid_points, false);
  v(s, "all_stable", p.all_stable, false);
  v(s, "hinf_within_gamma", p.hinf_within_gamma, false);
  v(s, "within_limits", p.within_limits, false);
  v(s, "all_converged", p.all_converged, false);
  v(s, "gamma", p.gamma, false);
  v(s, "max_real", p.max_real, false);
  v(s, "max_hinf_covered", p.max_hinf_covered, false);
  v(s, "max_hinf", p.max_hinf, false);
  v(s, "max_u_peak_V", p.max_u_peak_V, false);
  v(s, "max_x_peak_m", p.max_x_peak_m, false);
  v(s, "u_max_V", p.u_max_V, false);
  v(s, "x_max_m", p.x_max_m, false);
}

// Everything but the optional level-3 section (handled by the callers).
template <class F, class V>
void VisitFields(F& f, V&& v) {
  v("", "format_version", f.format_version, false);
  auto& pv = f.provenance;
  v("provenance", "activeseat_version", pv.activeseat_version, false);
  v("provenance", "created_utc", pv.created_utc, false);
  v("provenance", "params_file", pv.params_file, kOptional);
  v("provenance", "note", pv.note, kOptional);
  VisitConfig(f.controller, v);
  VisitSpec(f.design_spec, v);
  auto& d = f.design;
  v("design", "status", d.status, false);
  v("design", "message", d.message, false);
  v("design", "gamma_min", d.gamma_min, false);
  v("design", "gamma_min_epsilon", d.gamma_min_epsilon, false);
  v("design", "second_pass_status", d.second_pass_status, false);
  v("design", "second_pass_gamma", d.second_pass_gamma, false);
  v("design", "second_pass_epsilon", d.second_pass_epsilon, false);
  v("design", "target_gain", d.target_gain, false);
  v("design", "target_gain_stroke", d.target_gain_stroke, kOptional);
  auto& o = d.options;
  v("design.options", "mode", o.mode, false);
  v("design.options", "gamma_rel_tol", o.gamma_rel_tol, false);
  v("design.options", "delta", o.delta, false);
  v("design.options", "second_pass_epsilon", o.second_pass_epsilon, false);
  v("design.options", "skyhook_N_s_per_m", o.skyhook_N_s_per_m, false);
  v("design.options", "damping_cancellation_N_s_per_m", o.damping_cancellation_N_s_per_m, false);
  v("design.options", "certify_full_box", o.certify_full_box, false);
  v("design.options", "stroke_stiffness_N_per_m", o.stroke_stiffness_N_per_m, kOptional);
  v("design.options", "stroke_damping_N_s_per_m", o.stroke_damping_N_s_per_m, kOptional);
  v("design.options", "comfort_target_weight", o.comfort_target_weight, kOptional);
  v("design.options", "gain_schedule", o.gain_schedule, kOptional);
  v("design.options", "schedule_width_m", o.schedule_width_m, kOptional);
  v("design.options", "schedule_exponent", o.schedule_exponent, kOptional);
  v("design.options", "stopping_deceleration_m_per_s2", o.stopping_deceleration_m_per_s2,
    kOptional);
  v("certificate", "highest_level", f.certificate.highest_level, false);
  v("certificate", "digest", f.certificate.digest, kOptional);
  VisitLevel("certificate.level1", f.certificate.level1, v);
  VisitLevel("certificate.level2", f.certificate.level2, v);
}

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

std::string TomlString(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

std::string TomlDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Shortest text that reads back to the same double (exact round trip, e.g. 0.1, not
  // 0.10000000000000001).
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  std::string text(buf, res.ptr);
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

std::string TomlArray(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + TomlDouble(v[i]);
  return s + "]";
}

struct Writer {
  std::vector<std::pair<std::string, std::vector<std::string>>> sections;
  void Put(const char* s, const char* k, const std::string& v) {
    auto it = sections.begin();
    while (it != sections.end() && it->first != s) ++it;
    if (it == sections.end()) {
      sections.push_back({s, {}});
      it = sections.end() - 1;
    }
    it->second.push_back(std::string(k) + " = " + v);
  }
  void operator()(const char* s, const char* k, const double& v, bool) { Put(s, k, TomlDouble(v)); }
  void operator()(const char* s, const char* k, const std::optional<double>& v, bool) {
    if (v) Put(s, k, TomlDouble(*v));
  }
  void operator()(const char* s, const char* k, const int& v, bool) {
    Put(s, k, std::to_string(v));
  }
  void operator()(const char* s, const char* k, const bool& v, bool) {
    Put(s, k, v ? "true" : "false");
  }
  void operator()(const char* s, const char* k, const std::string& v, bool optional) {
    if (optional && v.empty()) return;  // an absent optional string reads back as ""
    Put(s, k, TomlString(v));
  }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void operator()(const char* s, const char* k, const E& v, bool) {
    Put(s, k, TomlString(EnumName(v)));
  }
  void operator()(const char* s, const char* k, const std::vector<double>& v, bool) {
    Put(s, k, TomlArray(v.data(), v.size()));
  }
  template <std::size_t N>
  void operator()(const char* s, const char* k, const std::array<double, N>& v, bool) {
    Put(s, k, TomlArray(v.data(), N));
  }
  void operator()(const char* s, const char* k, const Interval& v, bool) {
    Put(s, k, "{ min = " + TomlDouble(v.min) + ", max = " + TomlDouble(v.max) + " }");
  }
};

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

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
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
       " (schema: cpp/synthesis/controller_file.hpp).\n";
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

ControllerFile MakeControllerFile(const ControllerDesign& design, double sample_time_s,
                                  const PosteriorCheckResult* posterior) {
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(design.K(i)))
      throw ConfigError("design.K[" + std::to_string(i) + "]",
                        "= " + FormatValue(design.K(i)) + " (no gain was synthesised; status " +
                            SynthesisStatusName(design.status) + ": " + design.message + ")");
  ControllerFile f;
  f.provenance.activeseat_version = Version();
  f.provenance.created_utc = UtcNow();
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
  if (fd < 0)
    throw ConfigError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
  const std::string tmp(name.data());
  auto fail = [&](const char* what) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    throw ConfigError(path, std::string(what) + ": " + err);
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
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw ConfigError(path, "cannot close temporary file: " + err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw ConfigError(path, "cannot rename temporary file into place: " + err);
  }
}

}  // namespace activeseat
