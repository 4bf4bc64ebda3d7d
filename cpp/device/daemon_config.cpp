#include "device/daemon_config.hpp"

#include <arpa/inet.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "common/config_error.hpp"
#include "device/file_policy.hpp"
#include "plant/plant_params.hpp"

namespace activeseat {

const char* BackendKindName(BackendKind k) noexcept {
  switch (k) {
    case BackendKind::kSim:
      return "sim";
    case BackendKind::kUdp:
      return "udp";
    case BackendKind::kComedi:
      return "comedi";
    default:
      return "replay";
  }
}

const char* LogFormatName(LogFormat f) noexcept { return f == LogFormat::kCsv ? "csv" : "hdf5"; }

namespace {

std::string Describe(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string())
    os << '"' << *n.value<std::string>() << '"';
  else if (n.is_table())
    os << "a table";
  else if (n.is_array())
    os << "an array";
  else if (auto d = n.value_exact<double>())
    os << FormatValue(*d);
  else if (auto i = n.value_exact<std::int64_t>())
    os << *i;
  else if (auto b = n.value_exact<bool>())
    os << (*b ? "true" : "false");
  else
    os << "a " << n.type();
  return os.str();
}

// A TOML float, or an integer as a double; nullopt for any other node.
std::optional<double> NumberOf(const toml::node& n) {
  if (auto d = n.value_exact<double>()) return *d;
  if (auto i = n.value_exact<std::int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}

// One TOML table with the keys read from it tracked, so that Finish() can refuse unknown keys.
class Table {
 public:
  Table(const toml::table* t, std::string path) : t_(t), path_(std::move(path)) {}
  bool present() const { return t_ != nullptr; }
  /// The TOML table itself (null if absent), for the backends' own table parsers.
  const toml::table* raw() const { return t_; }
  std::string Key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  const toml::node* Node(const std::string& key) {
    used_.insert(key);
    return t_ ? t_->get(key) : nullptr;
  }
  [[noreturn]] void Bad(const std::string& key, const toml::node& n, const std::string& what) {
    throw ConfigError(Key(key), "= " + Describe(n) + " (" + what + ")");
  }

  bool Get(const std::string& key, double& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    const std::optional<double> d = NumberOf(*n);
    if (!d) Bad(key, *n, "must be a number");
    out = *d;
    return true;
  }
  bool Get(const std::string& key, std::int64_t& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    auto i = n->value_exact<std::int64_t>();
    if (!i) Bad(key, *n, "must be an integer");
    out = *i;
    return true;
  }
  bool Get(const std::string& key, int& out) {
    std::int64_t v = out;
    if (!Get(key, v)) return false;
    if (v < -2147483647LL || v > 2147483647LL)
      throw ConfigError(Key(key), "= " + std::to_string(v) + " (out of the int range)");
    out = static_cast<int>(v);
    return true;
  }
  bool Get(const std::string& key, bool& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    auto b = n->value_exact<bool>();
    if (!b) Bad(key, *n, "must be a boolean");
    out = *b;
    return true;
  }
  bool Get(const std::string& key, std::string& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    auto s = n->value_exact<std::string>();
    if (!s) Bad(key, *n, "must be a string");
    out = *s;
    return true;
  }
  template <class T, std::size_t N>
  bool Get(const std::string& key, std::array<T, N>& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a || a->size() != N) Bad(key, *n, "must be an array of " + std::to_string(N));
    for (std::size_t i = 0; i < N; ++i) {
      const toml::node& e = *a->get(i);
      const std::string ek = Key(key) + "[" + std::to_string(i) + "]";
      if constexpr (std::is_same_v<T, bool>) {
        auto b = e.value_exact<bool>();
        if (!b) throw ConfigError(ek, "= " + Describe(e) + " (must be a boolean)");
        out[i] = *b;
      } else {
        const std::optional<double> d = NumberOf(e);
        if (!d) throw ConfigError(ek, "= " + Describe(e) + " (must be a number)");
        out[i] = *d;
      }
    }
    return true;
  }
  bool Get(const std::string& key, std::vector<std::int64_t>& out) {
    const toml::node* n = Node(key);
    if (!n) return false;
    const toml::array* a = n->as_array();
    if (!a) Bad(key, *n, "must be an array of integers");
    out.clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      auto v = e.value_exact<std::int64_t>();
      if (!v || *v < 0 || *v > 4294967294LL)
        throw ConfigError(Key(key) + "[" + std::to_string(i) + "]",
                          "= " + Describe(e) + " (must be an integer id in [0, 4294967294])");
      out.push_back(*v);
    }
    return true;
  }
  Table Sub(const std::string& key) {
    const toml::node* n = Node(key);
    if (!n) return Table(nullptr, Key(key));
    if (!n->is_table()) Bad(key, *n, "must be a table");
    return Table(n->as_table(), Key(key));
  }
  // Unknown keys are errors.
  void Finish() const {
    if (!t_) return;
    for (const auto& [k, v] : *t_) {
      const std::string key(k.str());
      if (!used_.count(key)) throw ConfigError(Key(key), "= " + Describe(v) + " (unknown key)");
    }
  }

 private:
  const toml::table* t_;
  std::string path_;
  std::set<std::string> used_;
};

std::string Resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || p[0] == '/' || base_dir.empty()) return p;
  return base_dir + "/" + p;
}

const char* const kChannelTables[kNumSensorChannels] = {
    "platform_displacement", "seat_displacement", "seat_acceleration", "driver_acceleration"};

void ParseChannel(Table t, ChannelCalibration& c) {
  t.Get("adc_volts_per_count", c.adc_volts_per_count);
  t.Get("adc_offset_V", c.adc_offset_V);
  t.Get("sensor_zero_V", c.sensor_zero_V);
  t.Get("si_per_volt", c.si_per_volt);
  t.Get("valid_min_V", c.valid_min_V);
  t.Get("valid_max_V", c.valid_max_V);
  t.Get("has_error_value", c.has_error_value);
  t.Get("error_value_V", c.error_value_V);
  t.Get("error_tolerance_V", c.error_tolerance_V);
  t.Finish();
}

void ParseCalibration(Table t, CalibrationConfig& c) {
  for (int i = 0; i < kNumSensorChannels; ++i)
    ParseChannel(t.Sub(kChannelTables[i]), c.channels[i]);
  Table o = t.Sub("output");
  o.Get("dac_volts_per_count", c.output.dac_volts_per_count);
  o.Get("offset_V", c.output.offset_V);
  o.Get("polarity", c.output.polarity);
  int lo = c.output.dac_min_counts, hi = c.output.dac_max_counts;
  o.Get("dac_min_counts", lo);
  o.Get("dac_max_counts", hi);
  c.output.dac_min_counts = lo;
  c.output.dac_max_counts = hi;
  o.Finish();
  t.Finish();
  // Validate names fields "channels[i].x" / "output.x"; name the table instead.
  for (int i = 0; i < kNumSensorChannels; ++i) {
    CalibrationConfig one;
    one.channels[i] = c.channels[i];
    try {
      Validate(one);
    } catch (const ConfigError& e) {
      const std::string f = e.field();
      const std::string pre = "channels[" + std::to_string(i) + "].";
      const std::string name = f.rfind(pre, 0) == 0 ? f.substr(pre.size()) : f;
      std::string msg = std::string(e.what()).substr(f.size());
      if (msg.rfind(": ", 0) == 0) msg = msg.substr(2);
      if (msg.rfind(" ", 0) == 0) msg = msg.substr(1);
      throw ConfigError(t.Key(std::string(kChannelTables[i]) + "." + name), msg);
    }
  }
  Prefixed(t.Key(""), [&] { Validate(c); });
}

// A command limit `u_V` (config key `key`) the DAC can put out.
void RequireWithinDac(const std::string& key, double u_V, const OutputCalibration& output) {
  const double fs = DacFullScaleV(output);
  if (u_V > fs)
    throw ConfigError(key, "= " + FormatValue(u_V) + " (above the DAC's range of ±" +
                               FormatValue(fs) + " V, [calibration.output])");
}

// The supervisor's limits against the rig (the values Validate accepts as positive numbers).
void CheckRigSupervisor(const SupervisorConfig& s, const OutputCalibration& output) {
  for (const auto& [key, v] : {std::pair{"stroke_soft_limit_m", s.stroke_soft_limit_m},
                               std::pair{"stroke_hard_limit_m", s.stroke_hard_limit_m}})
    if (v > kMaxRigStrokeM)
      throw ConfigError(std::string("supervisor.") + key,
                        "= " + FormatValue(v) + " (at most " + FormatValue(kMaxRigStrokeM) +
                            " m: a seat suspension's stroke is a few hundred mm)");
  RequireWithinDac("supervisor.u_max_V", s.u_max_V, output);
}

}  // namespace

double DacFullScaleV(const OutputCalibration& output) {
  const double counts = std::min(std::fabs(static_cast<double>(output.dac_min_counts)),
                                 static_cast<double>(output.dac_max_counts));
  return std::max(0.0, counts) * output.dac_volts_per_count;
}

void CheckRigController(const AdaptiveWeightedConfig& c, const OutputCalibration& output) {
  auto gain = [](const std::string& key, double v) {
    if (!(std::fabs(v) <= kMaxRigGain))
      throw ConfigError(key, "= " + FormatValue(v) + " (|gain| must be at most " +
                                 FormatValue(kMaxRigGain) + " to drive the rig)");
  };
  for (int i = 0; i < 4; ++i) gain("controller.K[" + std::to_string(i) + "]", c.K[i]);
  if (c.gain_schedule != GainSchedule::kConstant)
    for (int i = 0; i < 4; ++i)
      gain("controller.K_stroke[" + std::to_string(i) + "]", c.K_stroke[i]);
  RequireWithinDac("controller.u_max_V", c.u_max_V, output);
  if (c.friction_compensation_V > c.u_max_V)
    throw ConfigError("controller.friction_compensation_V",
                      "= " + FormatValue(c.friction_compensation_V) +
                          " (must be at most controller.u_max_V = " + FormatValue(c.u_max_V) + ")");
}

namespace {

void ParseSupervisor(Table t, SupervisorConfig& s, double controller_u_max) {
  t.Get("min_value", s.min_value);
  t.Get("max_value", s.max_value);
  t.Get("max_rate_per_s", s.max_rate_per_s);
  t.Get("required", s.required);
  t.Get("max_missed_samples", s.max_missed_samples);
  t.Get("stroke_soft_limit_m", s.stroke_soft_limit_m);
  t.Get("stroke_hard_limit_m", s.stroke_hard_limit_m);
  if (!t.Get("u_max_V", s.u_max_V)) s.u_max_V = controller_u_max;
  t.Get("slew_rate_V_per_s", s.slew_rate_V_per_s);
  t.Get("ramp_s", s.ramp_s);
  t.Get("max_consecutive_overruns", s.max_consecutive_overruns);
  t.Get("max_overruns_per_window", s.max_overruns_per_window);
  t.Get("overrun_window_cycles", s.overrun_window_cycles);
  t.Finish();
  Prefixed("supervisor.", [&] { Validate(s); });
}

void ParseRt(Table t, RtSettings& r) {
  t.Get("period_s", r.period_s);
  t.Get("priority", r.priority);
  t.Get("cpu", r.cpu);
  t.Get("allow_non_rt", r.allow_non_rt);
  t.Get("paced_read_timeout_s", r.paced_read_timeout_s);
  t.Get("jitter_bin_ns", r.jitter_bin_ns);
  t.Get("log_ring_capacity", r.log_ring_capacity);
  t.Finish();
  RequirePositive("rt.period_s", r.period_s);
  if (r.priority < 0 || r.priority > 99)
    throw ConfigError("rt.priority", "= " + std::to_string(r.priority) + " (must be in [0, 99])");
  const long cpus = ::sysconf(_SC_NPROCESSORS_CONF);
  if (r.cpu < -1 || (cpus > 0 && r.cpu >= cpus))
    throw ConfigError("rt.cpu", "= " + std::to_string(r.cpu) + " (must be -1 or a CPU index, 0.." +
                                    std::to_string(cpus - 1) + " on this machine)");
  if (std::isnan(r.paced_read_timeout_s))
    r.paced_read_timeout_s = 1.5 * r.period_s;
  else
    RequirePositive("rt.paced_read_timeout_s", r.paced_read_timeout_s);
  if (r.jitter_bin_ns < 1)
    throw ConfigError("rt.jitter_bin_ns",
                      "= " + std::to_string(r.jitter_bin_ns) + " (must be >= 1)");
  if (r.log_ring_capacity < 16 || r.log_ring_capacity > (1LL << 26))
    throw ConfigError("rt.log_ring_capacity",
                      "= " + std::to_string(r.log_ring_capacity) + " (must be in [16, 2^26])");
}

void ParseLog(Table t, LogSettings& l, const std::string& base_dir) {
  t.Get("dir", l.dir);
  std::string fmt = LogFormatName(l.format);
  if (t.Get("format", fmt)) {
    if (fmt == "hdf5")
      l.format = LogFormat::kHdf5;
    else if (fmt == "csv")
      l.format = LogFormat::kCsv;
    else
      throw ConfigError("log.format", "= \"" + fmt + "\" (must be \"hdf5\" or \"csv\")");
  }
  t.Get("autostart", l.autostart);
  t.Get("flush_interval_s", l.flush_interval_s);
  t.Get("group", l.group);
  t.Get("reserve_bytes", l.reserve_bytes);
  t.Finish();
  if (l.dir.empty()) throw ConfigError("log.dir", "= \"\" (must not be empty)");
  l.dir = Resolve(base_dir, l.dir);
  RequireInRange("log.flush_interval_s", l.flush_interval_s, 1e-3, 60.0);
  if (l.group < -1 || l.group > 0x7fffffff)
    throw ConfigError("log.group", "= " + std::to_string(l.group) + " (must be -1 or a gid)");
  if (l.reserve_bytes < 0 || l.reserve_bytes > (1LL << 30))
    throw ConfigError("log.reserve_bytes",
                      "= " + std::to_string(l.reserve_bytes) + " (must be in [0, 2^30])");
}

void ParseControl(Table t, ControlSettings& c, const std::string& controller_dir,
                  const std::string& base_dir) {
  const bool has_socket = t.Get("socket", c.socket);
  const bool has_dir = t.Get("controller_dir", c.controller_dir);
  t.Get("idle_timeout_s", c.idle_timeout_s);
  t.Get("allowed_uids", c.allowed_uids);
  t.Get("allowed_gids", c.allowed_gids);
  t.Get("allow_owner", c.allow_owner);
  t.Get("allow_root", c.allow_root);
  t.Get("allow_uncertified", c.allow_uncertified);
  t.Finish();
  if (has_socket && c.socket.empty())
    throw ConfigError("control.socket", "= \"\" (must not be empty)");
  c.socket = has_socket ? Resolve(base_dir, c.socket) : kDefaultControlSocket;
  if (has_dir && c.controller_dir.empty())
    throw ConfigError("control.controller_dir", "= \"\" (must not be empty)");
  c.controller_dir = has_dir ? Resolve(base_dir, c.controller_dir) : controller_dir;
  RequireInRange("control.idle_timeout_s", c.idle_timeout_s, 0.05, 86400.0);
  for (auto u : c.allowed_uids)
    if (u < 0 || u > 0x7fffffff)
      throw ConfigError("control.allowed_uids", "= " + std::to_string(u) + " (not a uid)");
  for (auto g : c.allowed_gids)
    if (g < 0 || g > 0x7fffffff)
      throw ConfigError("control.allowed_gids", "= " + std::to_string(g) + " (not a gid)");
  if (c.socket.size() >= 108)
    throw ConfigError("control.socket", "= \"" + c.socket + "\" (longer than 107 bytes)");
}

// One parse function per backend table.
void ParseSim(Table t, DaemonConfig& d, const std::string& base_dir) {
  if (t.Get("params_file", d.sim_params_file)) {
    d.sim_params_file = Resolve(base_dir, d.sim_params_file);
    Prefixed("sim.params_file: ", [&] { d.sim.plant = LoadPlantParams(d.sim_params_file); });
  }
  t.Get("delay_s", d.sim.delay_s);
  t.Get("substeps", d.sim.substeps);
  t.Get("sine_hz", d.sim_sine_hz);
  t.Get("sine_amplitude_m", d.sim_sine_amplitude_m);
  t.Finish();
  RequirePositive("sim.sine_hz", d.sim_sine_hz);
  RequireNonNegative("sim.sine_amplitude_m", d.sim_sine_amplitude_m);
  d.sim.sample_time_s = d.rt.period_s;
  d.sim.calibration = d.calibration;
  Prefixed("sim.", [&] { Validate(d.sim); });
}

void ParseUdp(Table t, DaemonConfig& d) {
  if (!t.present() && d.backend == BackendKind::kUdp)
    throw ConfigError("udp", "missing (the [udp] table is required for backend = \"udp\")");
  t.Get("box_address", d.udp.box_address);
  t.Get("box_port", d.udp.box_port);
  t.Get("local_address", d.udp.local_address);
  t.Get("local_port", d.udp.local_port);
  t.Get("seq_window", d.udp.seq_window);
  t.Finish();
  d.udp.safe_dac_counts = Calibration(d.calibration).CommandToCounts(0.0);
  if (d.backend == BackendKind::kUdp || t.present()) Prefixed("udp.", [&] { Validate(d.udp); });
}

}  // namespace

DaemonConfig ParseDaemonConfig(const std::string& text, const std::string& origin,
                               const std::string& base_dir) {
  DaemonConfig d;
  d.origin = origin;
  d.text = text;
  Prefixed(origin + ": ", [&] {
    toml::table root;
    try {
      root = toml::parse(text, origin);
    } catch (const toml::parse_error& e) {
      std::ostringstream os;
      os << e.description() << " (line " << e.source().begin.line << ")";
      throw ConfigError("toml", os.str());
    }
    Table t(&root, "");
    std::int64_t version = 1;
    if (t.Get("format_version", version) && version != 1)
      throw ConfigError("format_version", "= " + std::to_string(version) + " (supported: 1)");
    std::string backend;
    if (!t.Get("backend", backend))
      throw ConfigError("backend", "missing (one of \"sim\", \"udp\", \"comedi\", \"replay\")");
    if (backend == "sim")
      d.backend = BackendKind::kSim;
    else if (backend == "udp")
      d.backend = BackendKind::kUdp;
    else if (backend == "comedi")
      d.backend = BackendKind::kComedi;
    else if (backend == "replay")
      d.backend = BackendKind::kReplay;
    else
      throw ConfigError(
          "backend", "= \"" + backend + "\" (must be \"sim\", \"udp\", \"comedi\" or \"replay\")");
    if (!t.Get("controller_file", d.controller_path))
      throw ConfigError("controller_file", "missing (path of the controller file to run)");
    d.controller_path = Resolve(base_dir, d.controller_path);
    d.controller_text =
        ReadRegularFile(d.controller_path, "controller_file", kMaxControllerFileBytes);
    Prefixed("controller_file: ",
             [&] { d.controller = ParseControllerFile(d.controller_text, d.controller_path); });

    ParseRt(t.Sub("rt"), d.rt);
    const double ctrl_T = d.controller.controller.sample_time_s;
    if (std::fabs(ctrl_T - d.rt.period_s) > 1e-9 * d.rt.period_s)
      throw ConfigError("controller_file",
                        "= \"" + d.controller_path + "\" (sample_time_s = " + FormatValue(ctrl_T) +
                            " must equal rt.period_s = " + FormatValue(d.rt.period_s) + ")");
    d.loop.period_s = d.rt.period_s;
    d.loop.paced_read_timeout_s = d.rt.paced_read_timeout_s;
    d.loop.jitter_bin_ns = d.rt.jitter_bin_ns;

    ParseCalibration(t.Sub("calibration"), d.calibration);
    d.supervisor.sample_time_s = d.rt.period_s;
    Prefixed("controller_file: ",
             [&] { CheckRigController(d.controller.controller, d.calibration.output); });
    ParseSupervisor(t.Sub("supervisor"), d.supervisor, d.controller.controller.u_max_V);
    CheckRigSupervisor(d.supervisor, d.calibration.output);
    ParseLog(t.Sub("log"), d.log, base_dir);
    const auto slash = d.controller_path.rfind('/');
    ParseControl(
        t.Sub("control"), d.control,
        slash == std::string::npos || slash == 0 ? "/" : d.controller_path.substr(0, slash),
        base_dir);

    Table sim = t.Sub("sim");
    Table udp = t.Sub("udp");
    Table comedi = t.Sub("comedi");
    Table replay = t.Sub("replay");
    ParseSim(sim, d, base_dir);
    ParseUdp(udp, d);
    // The comedi and replay tables are read by their backends' own parsers (which check their
    // keys); a table that is present is validated even when another backend is selected.
    if (comedi.present()) {
      d.comedi = ParseComediBackendConfig(*comedi.raw(), "comedi");
      d.comedi.calibration = d.calibration;
    } else if (d.backend == BackendKind::kComedi) {
      throw ConfigError("comedi",
                        "missing (the [comedi] table is required for backend = "
                        "\"comedi\")");
    }
#ifndef ACTIVESEAT_HAVE_COMEDI
    if (d.backend == BackendKind::kComedi)
      throw ConfigError("backend",
                        "= \"comedi\" (this build has no comedi backend: comedilib was not found)");
#endif
    if (replay.present()) {
      d.replay = ParseReplayBackendConfig(*replay.raw(), "replay");
      d.replay.file = Resolve(base_dir, d.replay.file);
      d.replay.calibration = d.calibration;
      // The log is replayed one row per cycle: unless given, its period must be the loop's, so
      // that a log of another rate is refused at start instead of replayed at the wrong speed.
      if (std::isnan(d.replay.sample_time_s)) d.replay.sample_time_s = d.rt.period_s;
    } else if (d.backend == BackendKind::kReplay) {
      throw ConfigError("replay",
                        "missing (the [replay] table is required for backend = "
                        "\"replay\")");
    }
    t.Finish();
  });
  return d;
}

DaemonConfig LoadDaemonConfig(const std::string& path) {
  // A regular file of at most 1 MiB (a FIFO or /dev/zero as the config is refused, not read).
  const std::string text = ReadRegularFile(path, "config", kMaxControllerFileBytes);
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return ParseDaemonConfig(text, path, dir.empty() ? "/" : dir);
}

bool DrivesRealHardware(const DaemonConfig& c) {
  if (c.backend == BackendKind::kComedi) return true;
  if (c.backend != BackendKind::kUdp) return false;
  in_addr a{};
  if (inet_pton(AF_INET, c.udp.box_address.c_str(), &a) != 1) return true;
  return (ntohl(a.s_addr) >> 24) != 127;
}

}  // namespace activeseat
