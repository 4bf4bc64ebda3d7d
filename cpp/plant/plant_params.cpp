#include "plant/plant_params.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "common/config_error.hpp"
#include "common/regular_file.hpp"

namespace activeseat {
namespace {

// One field list drives parsing, serialisation and unknown-key detection.
template <class P, class V>
void VisitFields(P& p, V&& v) {
  v("", "name", p.name);
  v("", "g_m_per_s2", p.g_m_per_s2);
  v("driver_seat", "m_d_kg", p.driver_seat.m_d_kg);
  v("driver_seat", "m_s_kg", p.driver_seat.m_s_kg);
  v("driver_seat", "k_d_N_per_m", p.driver_seat.k_d_N_per_m);
  v("driver_seat", "c_d_N_s_per_m", p.driver_seat.c_d_N_s_per_m);
  v("driver_seat", "rigid_driver", p.driver_seat.rigid_driver);
  v("suspension", "k_s_N_per_m", p.suspension.k_s_N_per_m);
  v("suspension", "c_s_N_s_per_m", p.suspension.c_s_N_s_per_m);
  v("suspension", "c_viscous_N_s_per_m", p.suspension.c_viscous_N_s_per_m);
  v("suspension", "elastic_model", p.suspension.elastic_model);
  v("scissor", "arm_length_m", p.scissor.arm_length_m);
  v("scissor", "h0_m", p.scissor.h0_m);
  v("scissor", "gear_ratio", p.scissor.gear_ratio);
  v("scissor", "k_T_N_m_per_V", p.scissor.k_T_N_m_per_V);
  v("scissor", "k_h_N_per_m", p.scissor.k_h_N_per_m);
  v("scissor", "preload_N", p.scissor.preload_N);
  v("scissor", "motor_at_centre_pivot", p.scissor.motor_at_centre_pivot);
  v("friction", "model", p.friction.model);
  v("friction", "f_c_N", p.friction.f_c_N);
  v("friction", "v_eps_m_per_s", p.friction.v_eps_m_per_s);
  v("friction", "static_ratio", p.friction.static_ratio);
  v("bouc_wen", "enabled", p.bouc_wen.enabled);
  v("bouc_wen", "c_h_N_s_per_m", p.bouc_wen.c_h_N_s_per_m);
  v("bouc_wen", "alpha_N_per_m", p.bouc_wen.alpha_N_per_m);
  v("bouc_wen", "A", p.bouc_wen.A);
  v("bouc_wen", "beta_per_m", p.bouc_wen.beta_per_m);
  v("bouc_wen", "gamma_per_m", p.bouc_wen.gamma_per_m);
  v("bouc_wen", "n", p.bouc_wen.n);
  v("end_stop", "x_max_m", p.end_stop.x_max_m);
  v("end_stop", "clearance_m", p.end_stop.clearance_m);
  v("end_stop", "k_stop_N_per_m", p.end_stop.k_stop_N_per_m);
  v("end_stop", "c_stop_N_s_per_m", p.end_stop.c_stop_N_s_per_m);
  v("end_stop", "damping_ramp_m", p.end_stop.damping_ramp_m);
  v("actuator", "enabled", p.actuator.enabled);
  v("actuator", "F_max_N", p.actuator.F_max_N);
  v("actuator", "tau_bar_s", p.actuator.tau_bar_s);
  v("actuator", "lowpass_hz", p.actuator.lowpass_hz);
  v("actuator", "gain_model", p.actuator.gain_model);
}

// Enum <-> string tables.
const std::map<std::string, ElasticModel> kElastic = {{"linear", ElasticModel::kLinear},
                                                      {"scissor", ElasticModel::kScissor}};
const std::map<std::string, FrictionModel> kFriction = {{"off", FrictionModel::kOff},
                                                        {"smooth", FrictionModel::kSmooth},
                                                        {"stick_slip", FrictionModel::kStickSlip}};
const std::map<std::string, ActuatorGainModel> kGain = {{"scissor", ActuatorGainModel::kScissor},
                                                        {"constant", ActuatorGainModel::kConstant}};

template <class E>
const std::map<std::string, E>& Table();
template <>
const std::map<std::string, ElasticModel>& Table() {
  return kElastic;
}
template <>
const std::map<std::string, FrictionModel>& Table() {
  return kFriction;
}
template <>
const std::map<std::string, ActuatorGainModel>& Table() {
  return kGain;
}

template <class E>
std::string EnumName(E e) {
  for (const auto& [k, v] : Table<E>())
    if (v == e) return k;
  return "?";
}

std::string Dotted(const char* section, const char* key) {
  return std::string(section).empty() ? std::string(key) : std::string(section) + "." + key;
}

// Reads one field from the parsed TOML document.
struct Reader {
  const toml::table& root;
  const std::string& origin;

  const toml::node* Find(const char* section, const char* key) const {
    const toml::node* n = nullptr;
    if (std::string(section).empty()) {
      n = root.get(key);
    } else if (const toml::table* t = root[section].as_table()) {
      n = t->get(key);
    }
    if (n && n->is_table()) {
      const toml::table& vt = *n->as_table();
      for (const auto& [k, _] : vt) {
        const std::string ks(k.str());
        if (ks != "value" && ks != "unit" && ks != "source" && ks != "note")
          throw ConfigError(origin + ": " + Dotted(section, key),
                            "unknown key '" + ks + "' (allowed: value, unit, source, note)");
      }
      n = vt.get("value");
      if (!n) throw ConfigError(origin + ": " + Dotted(section, key), "table without 'value'");
    }
    return n;
  }
  [[noreturn]] void TypeError(const char* section, const char* key, const char* want) const {
    throw ConfigError(origin + ": " + Dotted(section, key), std::string("expected ") + want);
  }
  void operator()(const char* s, const char* k, double& out) const {
    const toml::node* n = Find(s, k);
    if (!n) return;
    if (auto d = n->value<double>()) {
      out = *d;
    } else {
      TypeError(s, k, "a number");
    }
  }
  void operator()(const char* s, const char* k, bool& out) const {
    const toml::node* n = Find(s, k);
    if (!n) return;
    if (!n->is_boolean()) TypeError(s, k, "true or false");
    out = n->as_boolean()->get();
  }
  void operator()(const char* s, const char* k, std::string& out) const {
    const toml::node* n = Find(s, k);
    if (!n) return;
    if (!n->is_string()) TypeError(s, k, "a string");
    out = n->as_string()->get();
  }
  template <class E>
  void operator()(const char* s, const char* k, E& out) const {
    const toml::node* n = Find(s, k);
    if (!n) return;
    if (!n->is_string()) TypeError(s, k, "a string");
    const std::string v = n->as_string()->get();
    const auto& table = Table<E>();
    auto it = table.find(v);
    if (it == table.end()) {
      std::string allowed;
      for (const auto& [name, _] : table) allowed += (allowed.empty() ? "" : ", ") + name;
      throw ConfigError(origin + ": " + Dotted(s, k), "= '" + v + "' (allowed: " + allowed + ")");
    }
    out = it->second;
  }
};

std::string TomlString(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

struct Writer {
  std::map<std::string, std::vector<std::string>> lines;
  void Put(const char* s, const char* k, const std::string& v) {
    lines[s].push_back(std::string(k) + " = " + v);
  }
  void operator()(const char* s, const char* k, const double& v) {
    // The shortest text that reads back as the same double (9.81, not 9.8100000000000005), in
    // Python's repr style: positional for 1e-4 <= |v| < 1e16 (200000.0), else scientific.
    char buf[400];
    const double mag = std::fabs(v);
    const auto format = mag == 0.0 || (mag >= 1e-4 && mag < 1e16) ? std::chars_format::fixed
                                                                  : std::chars_format::scientific;
    const auto end = std::to_chars(buf, buf + sizeof(buf), v, format).ptr;
    std::string text(buf, end);
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    if (std::isinf(v)) text = v > 0 ? "inf" : "-inf";
    if (std::isnan(v)) text = "nan";
    Put(s, k, text);
  }
  void operator()(const char* s, const char* k, const bool& v) { Put(s, k, v ? "true" : "false"); }
  void operator()(const char* s, const char* k, const std::string& v) { Put(s, k, TomlString(v)); }
  template <class E>
  void operator()(const char* s, const char* k, const E& v) {
    Put(s, k, TomlString(EnumName(v)));
  }
};

void CheckUnknownKeys(const toml::table& root, const std::string& origin) {
  std::map<std::string, std::set<std::string>> known;
  PlantParams dummy;
  VisitFields(dummy, [&](const char* s, const char* k, auto&) { known[s].insert(k); });
  for (const auto& [key, node] : root) {
    const std::string ks(key.str());
    if (known.count(ks) && ks != "") {
      const toml::table* t = node.as_table();
      if (!t) throw ConfigError(origin + ": " + ks, "expected a table [" + ks + "]");
      for (const auto& [sub, _] : *t) {
        if (!known[ks].count(std::string(sub.str())))
          throw ConfigError(origin + ": " + ks + "." + std::string(sub.str()), "unknown key");
      }
    } else if (!known[""].count(ks)) {
      throw ConfigError(origin + ": " + ks, "unknown key or section");
    }
  }
}

}  // namespace

void Validate(const PlantParams& p) {
  const auto& ds = p.driver_seat;
  RequirePositive("driver_seat.m_d_kg", ds.m_d_kg);
  RequirePositive("driver_seat.m_s_kg", ds.m_s_kg);
  RequirePositive("driver_seat.k_d_N_per_m", ds.k_d_N_per_m);
  RequireNonNegative("driver_seat.c_d_N_s_per_m", ds.c_d_N_s_per_m);
  RequirePositive("g_m_per_s2", p.g_m_per_s2);
  RequirePositive("suspension.k_s_N_per_m", p.suspension.k_s_N_per_m);
  RequireNonNegative("suspension.c_s_N_s_per_m", p.suspension.c_s_N_s_per_m);
  RequireNonNegative("suspension.c_viscous_N_s_per_m", p.suspension.c_viscous_N_s_per_m);
  const auto& sc = p.scissor;
  RequirePositive("scissor.arm_length_m", sc.arm_length_m);
  RequirePositive("scissor.h0_m", sc.h0_m);
  RequirePositive("scissor.gear_ratio", sc.gear_ratio);
  RequirePositive("scissor.k_T_N_m_per_V", sc.k_T_N_m_per_V);
  RequirePositive("scissor.k_h_N_per_m", sc.k_h_N_per_m);
  RequireNonNegative("scissor.preload_N", sc.preload_N);
  const auto& es = p.end_stop;
  RequirePositive("end_stop.x_max_m", es.x_max_m);
  RequireNonNegative("end_stop.clearance_m", es.clearance_m);
  RequireNonNegative("end_stop.k_stop_N_per_m", es.k_stop_N_per_m);
  RequireNonNegative("end_stop.c_stop_N_s_per_m", es.c_stop_N_s_per_m);
  RequirePositive("end_stop.damping_ramp_m", es.damping_ramp_m);
  if (es.x_max_m >= sc.h0_m)
    throw ConfigError("end_stop.x_max_m", "= " + FormatValue(es.x_max_m) +
                                              " (must be < scissor.h0_m = " + FormatValue(sc.h0_m) +
                                              ", the seat cannot go below the base)");
  // The bump region must stay inside the geometry: h0 + x_max + clearance (+ margin) < L.
  if (sc.arm_length_m <= sc.h0_m + es.x_max_m + es.clearance_m)
    throw ConfigError("scissor.arm_length_m",
                      "= " + FormatValue(sc.arm_length_m) +
                          " (must be > h0 + x_max + clearance = " +
                          FormatValue(sc.h0_m + es.x_max_m + es.clearance_m) + ")");
  const auto& fr = p.friction;
  RequireNonNegative("friction.f_c_N", fr.f_c_N);
  RequirePositive("friction.v_eps_m_per_s", fr.v_eps_m_per_s);
  if (!std::isfinite(fr.static_ratio) || fr.static_ratio < 1.0)
    throw ConfigError("friction.static_ratio",
                      "= " + FormatValue(fr.static_ratio) + " (must be finite and >= 1)");
  const auto& bw = p.bouc_wen;
  RequireNonNegative("bouc_wen.c_h_N_s_per_m", bw.c_h_N_s_per_m);
  RequireNonNegative("bouc_wen.alpha_N_per_m", bw.alpha_N_per_m);
  RequirePositive("bouc_wen.A", bw.A);
  RequireFinite("bouc_wen.beta_per_m", bw.beta_per_m);
  RequireFinite("bouc_wen.gamma_per_m", bw.gamma_per_m);
  if (!std::isfinite(bw.n) || bw.n < 1.0)
    throw ConfigError("bouc_wen.n", "= " + FormatValue(bw.n) + " (must be finite and >= 1)");
  if (bw.enabled && bw.alpha_N_per_m > 0.0 && bw.beta_per_m + bw.gamma_per_m <= 0.0)
    throw ConfigError("bouc_wen.gamma_per_m",
                      "= " + FormatValue(bw.gamma_per_m) + " (beta + gamma must be > 0, got " +
                          FormatValue(bw.beta_per_m + bw.gamma_per_m) + "; z would be unbounded)");
  const auto& ac = p.actuator;
  RequirePositive("actuator.F_max_N", ac.F_max_N);
  RequireNonNegative("actuator.tau_bar_s", ac.tau_bar_s);
  if (std::isnan(ac.lowpass_hz))
    throw ConfigError("actuator.lowpass_hz", "= nan (use 0 or inf to disable the low-pass)");
}

PlantParams ParsePlantParams(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << e.description() << " (line " << e.source().begin.line << ")";
    throw ConfigError(origin, os.str());
  }
  CheckUnknownKeys(root, origin);
  PlantParams p;
  Reader reader{root, origin};
  VisitFields(p, reader);
  Validate(p);
  return p;
}

PlantParams LoadPlantParams(const std::string& path) {
  const std::string text = ReadRegularFile(path, "params file");
  if (!HasTomlContent(text))
    throw ConfigError("params file", "= \"" + path +
                                         "\" (has no parameters: empty, or only comments; a "
                                         "params file names at least the set, e.g. name = ...)");
  return ParsePlantParams(text, path);
}

std::string PlantParamsToToml(const PlantParams& params) {
  Writer w;
  VisitFields(params, w);
  std::string out = "# activeseat plant parameters (SI units; see cpp/plant/plant_params.hpp)\n";
  for (const auto& l : w.lines[""]) out += l + "\n";
  for (const auto& [section, lines] : w.lines) {
    if (section.empty()) continue;
    out += "\n[" + section + "]\n";
    for (const auto& l : lines) out += l + "\n";
  }
  return out;
}

PlantParams PassiveDamperBaseline(const PlantParams& active, double c_N_s_per_m) {
  RequireNonNegative("c_N_s_per_m", c_N_s_per_m);
  PlantParams p = active;
  p.name = active.name + "+damper";
  p.actuator.enabled = false;
  p.bouc_wen.enabled = false;
  p.suspension.c_viscous_N_s_per_m = c_N_s_per_m;
  return p;
}

}  // namespace activeseat
