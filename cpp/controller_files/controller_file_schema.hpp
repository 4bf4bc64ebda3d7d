// The one field list of the controller file format (cpp/controller_files/controller_file.hpp): enum
// tables, the Visit* templates that parsing, writing, unknown-key detection and the certificate
// digest all walk, and the TOML writer. Internal: included by controller_file.cpp and
// controller_file_check.cpp only.
#pragma once

#include <toml++/toml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "controller_files/controller_file.hpp"

namespace activeseat::controller_file_schema {

// ---- Enum <-> string tables ---------------------------------------------------------------------

template <class E>
using EnumTable = std::vector<std::pair<std::string, E>>;

inline const EnumTable<FilterVariant>& Table(FilterVariant*) {
  static const EnumTable<FilterVariant> t = {{"A", FilterVariant::kA}, {"B", FilterVariant::kB}};
  return t;
}
inline const EnumTable<RhoForm>& Table(RhoForm*) {
  static const EnumTable<RhoForm> t = {{"gaussian", RhoForm::kGaussian},
                                       {"rational", RhoForm::kRational}};
  return t;
}
inline const EnumTable<RhoInterval>& Table(RhoInterval*) {
  static const EnumTable<RhoInterval> t = {{"global", RhoInterval::kGlobal},
                                           {"within_stroke", RhoInterval::kWithinStroke}};
  return t;
}
inline const EnumTable<AccelerationSource>& Table(AccelerationSource*) {
  static const EnumTable<AccelerationSource> t = {{"driver", AccelerationSource::kDriver},
                                                  {"seat", AccelerationSource::kSeat}};
  return t;
}
inline const EnumTable<DesignMode>& Table(DesignMode*) {
  static const EnumTable<DesignMode> t = {
      {DesignModeName(DesignMode::kGammaOptimal), DesignMode::kGammaOptimal},
      {DesignModeName(DesignMode::kIsolation), DesignMode::kIsolation},
      {DesignModeName(DesignMode::kMinimumGain), DesignMode::kMinimumGain},
      {DesignModeName(DesignMode::kScheduled), DesignMode::kScheduled}};
  return t;
}
inline const EnumTable<GainSchedule>& Table(GainSchedule*) {
  static const EnumTable<GainSchedule> t = {{"constant", GainSchedule::kConstant},
                                            {"stopping_point", GainSchedule::kStoppingPoint},
                                            {"deformation", GainSchedule::kDeformation}};
  return t;
}

template <class E>
inline std::string EnumName(E e) {
  for (const auto& [k, v] : Table(static_cast<E*>(nullptr)))
    if (v == e) return k;
  throw ConfigError("enum", "= " + std::to_string(static_cast<int>(e)) + " (not a valid value)");
}

inline const std::vector<std::string>& SynthesisStatusNames() {
  static const std::vector<std::string> v = {
      SynthesisStatusName(SynthesisStatus::kNotRun),
      SynthesisStatusName(SynthesisStatus::kFeasible),
      SynthesisStatusName(SynthesisStatus::kInfeasible),
      SynthesisStatusName(SynthesisStatus::kNumericalTrouble)};
  return v;
}
inline const std::vector<std::string>& PosteriorStatusNames() {
  static const std::vector<std::string> v = {PosteriorStatusName(PosteriorStatus::kNotRun),
                                             PosteriorStatusName(PosteriorStatus::kPassed),
                                             PosteriorStatusName(PosteriorStatus::kFailed),
                                             PosteriorStatusName(PosteriorStatus::kNotConverged)};
  return v;
}

inline std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// ---- The one field list: parsing, writing and unknown-key detection -----------------------------
// v(section, key, field, optional). Sections are dotted TOML table paths ("" = root).

constexpr bool kOptional = true;

// The [controller] fields, in file order: the filter and ρ (VisitFilter), u_max (VisitLaw and
// VisitConfig) and the gain schedule (VisitSchedule) shape the law, and the certificate digest
// covers them (VisitLaw); VisitConfig adds the runtime fields between them.
template <class C, class V>
inline void VisitFilter(C& c, V&& v) {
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
}

template <class C, class V>
inline void VisitSchedule(C& c, V&& v) {
  const char* s = "controller";
  v(s, "gain_schedule", c.gain_schedule, kOptional);
  v(s, "K_stroke", c.K_stroke, kOptional);
  v(s, "schedule_width_m", c.schedule_width_m, kOptional);
  v(s, "schedule_exponent", c.schedule_exponent, kOptional);
  v(s, "stopping_deceleration_m_per_s2", c.stopping_deceleration_m_per_s2, kOptional);
}

// The fields that shape the law (the certificate digest covers them).
template <class C, class V>
inline void VisitLaw(C& c, V&& v) {
  VisitFilter(c, v);
  v("controller", "u_max_V", c.u_max_V, false);
  VisitSchedule(c, v);
}

// The keys a version-1 file does not have.
inline const std::set<std::string>& Version2Keys() {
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
inline void VisitConfig(C& c, V&& v) {
  const char* s = "controller";
  VisitFilter(c, v);
  v(s, "rate_filter_hz", c.rate_filter_hz, false);
  v(s, "acceleration_source", c.acceleration_source, false);
  v(s, "friction_compensation_V", c.friction_compensation_V, true);
  v(s, "friction_compensation_velocity_m_per_s", c.friction_compensation_velocity_m_per_s, true);
  v(s, "u_max_V", c.u_max_V, false);
  v(s, "slew_rate_V_per_s", c.slew_rate_V_per_s, false);
  v(s, "enable_ramp_s", c.enable_ramp_s, false);
  v(s, "start_enabled", c.start_enabled, false);
  VisitSchedule(c, v);
}

template <class D, class V>
inline void VisitSpec(D& d, V&& v) {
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
inline void VisitLevel(const char* s, L& l, V&& v) {
  v(s, "status", l.status, false);
  v(s, "message", l.message, false);
  v(s, "gamma", l.gamma, false);
  v(s, "tau_bar_s", l.tau_bar_s, false);
  v(s, "vertex_count", l.vertex_count, false);
  v(s, "with_constraints", l.with_constraints, false);
}

constexpr const char* kLevel3 = "certificate.level3";

template <class P, class V>
inline void VisitPosterior(P& p, V&& v) {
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
inline void VisitFields(F& f, V&& v) {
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

inline std::string TomlString(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

inline std::string TomlDouble(double v) {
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

inline std::string TomlArray(const double* v, std::size_t n) {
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

}  // namespace activeseat::controller_file_schema
