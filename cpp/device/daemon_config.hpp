// The configuration of the rig daemon activeseatd: one TOML file (data/rig/*.toml are examples).
//
// This header is the single source of the file format documentation (docs/rig.md refers here).
//
// ## Schema, format_version = 1
//
// Unknown keys or tables, wrong types and invalid values are errors: ConfigError naming the
// dotted key (e.g. `supervisor.stroke_soft_limit_m`) and the value; the origin (file name)
// prefixes the field. Relative paths are relative to the directory of the config file.
//
//   format_version = 1                 (optional) integer, the only supported version
//   backend = "sim" | "udp" | "comedi" | "replay"      required; its table below is used
//   controller_file = "..."            required: a controller file
//   (controller_files/controller_file.hpp);
//                                      its sample time must equal rt.period_s
//
//   [sim]                              (optional) SimBackendConfig: the simulated rig
//   params_file = "..."                (optional) plant parameter TOML (default: paper nominal)
//   delay_s = 0.004                    (optional) actuation delay [s] (default: plant τ̄)
//   substeps = 8                       (optional) RK4 steps per sample, 1..1000
//   sine_hz = 2.0                      (optional) platform sine frequency [Hz], > 0
//   sine_amplitude_m = 0.0             (optional) its amplitude [m], >= 0 (0 = platform at rest);
//                                      1 s fade-in, as activeseat-virtual-rig
//   [udp]                              UdpBackendConfig (required for backend = "udp")
//   box_address = "127.0.0.1"; box_port = 40000 (required); local_address; local_port;
//   seq_window = 1000                  (optional) largest sequence step [frames] of one stream,
//                                      1..2^30: a frame further away, or of another box session,
//                                      is dropped and faults the supervisor (link) until reset
//   [comedi]                           ComediBackendConfig (device/daq_channel_map.hpp; required
//                                      for backend = "comedi"; that backend is built only when
//                                      comedilib is found): device, use_card_calibration,
//                                      [comedi.inputs.<channel>], [comedi.output],
//                                      [comedi.drive_enable], [comedi.estop]
//   [replay]                           ReplayBackendConfig (device/replay_backend.hpp; required
//                                      for backend = "replay"): file (relative to this file),
//                                      loop, start_offset_s, sample_time_s, sequence_column,
//                                      [replay.columns]
//   Both take the [calibration] tables below.
//
//   [calibration.platform_displacement], [calibration.seat_displacement],
//   [calibration.seat_acceleration], [calibration.driver_acceleration]   (optional each)
//       ChannelCalibration fields: adc_volts_per_count, adc_offset_V, sensor_zero_V,
//       si_per_volt, valid_min_V, valid_max_V, has_error_value, error_value_V, error_tolerance_V
//   [calibration.output]               (optional) OutputCalibration fields: dac_volts_per_count,
//                                      offset_V, polarity, dac_min_counts, dac_max_counts
//
//   [supervisor]                       (optional) SupervisorConfig fields, same names and units:
//   min_value, max_value, max_rate_per_s = [4 numbers] (SensorChannel order; inf allowed for the
//   rate), required = [4 booleans], max_missed_samples, stroke_soft_limit_m,
//   stroke_hard_limit_m, u_max_V (default: the controller file's controller.u_max_V),
//   slew_rate_V_per_s (inf = off), ramp_s, max_consecutive_overruns, max_overruns_per_window,
//   overrun_window_cycles. sample_time_s is rt.period_s (not a key).
//
//   [rt]                               (optional)
//   period_s = 0.002                   loop period T_s [s]
//   priority = 80                      SCHED_FIFO priority 1..99; 0 = do not ask for SCHED_FIFO
//   cpu = -1                           CPU to pin the RT thread to (-1 = no pinning)
//   allow_non_rt = false               run (and drive real hardware) without SCHED_FIFO/mlockall
//   paced_read_timeout_s               read timeout of paced backends [s] (default 1.5 periods)
//   jitter_bin_ns = 10000              bin width of the loop's jitter histogram [ns]
//   log_ring_capacity = 65536          records of the RT → writer ring (>= 16)
//
//   [log]                              (optional)
//   dir = "."                          directory of the telemetry files (start_log takes a file
//                                      name in it, never a path)
//   format = "hdf5" | "csv"            default format of start_log
//   autostart = false                  start logging at daemon start (exit 1 if it cannot)
//   flush_interval_s = 1.0             HDF5/CSV flush period of the writer [s], in (0, 60]
//   group = -1                         gid of the log files (mode 0640); -1 = the daemon's
//   reserve_bytes = 262144             space reserved next to an open log for its last metadata
//                                      write and kept free by every flush [bytes], 0..1 GiB
//
//   [control]                          (optional) the control socket (docs/rig.md, contract)
//   socket = "..."                     path (default /run/activeseat/activeseatd.sock); a missing
//                                      directory is created (one level, mode 0750); a directory
//                                      writable by every user (/tmp) gets a warning at start:
//                                      a local user could create the socket there first
//   controller_dir = "..."             load_controller reads files only from here (default:
//                                      the directory of controller_file)
//   idle_timeout_s = 10                a connection without a request for this long is closed
//   allowed_uids = [ ... ]             peer uids allowed besides root and the daemon's owner
//   allowed_gids = [ ... ]             peer gids allowed
//   allow_owner = true                 allow the daemon's own uid
//   allow_root = true                  allow uid 0
//   allow_uncertified = false          arm a controller whose certificate does not cover its
//                                      law (CertifiedLevel 0: a hand-edited gain, a version-1
//                                      file, no certified level); logged when used
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "controller_files/controller_file.hpp"
#include "device/calibration.hpp"
#include "device/daq_channel_map.hpp"
#include "device/replay_backend.hpp"
#include "device/rt_loop.hpp"
#include "device/sim_backend.hpp"
#include "device/supervisor.hpp"
#include "device/udp_backend.hpp"

namespace activeseat {

/// Which IoBackend the daemon drives.
enum class BackendKind { kSim, kUdp, kComedi, kReplay };
/// "sim", "udp", "comedi", "replay".
const char* BackendKindName(BackendKind k) noexcept;

/// Telemetry file format.
enum class LogFormat { kHdf5, kCsv };
/// "hdf5", "csv".
const char* LogFormatName(LogFormat f) noexcept;

/// [rt]: the RT thread.
struct RtSettings {
  double period_s = 0.002;  ///< T_s [s], finite and > 0
  int priority = 80;        ///< SCHED_FIFO priority, 0 (none) or 1..99
  int cpu = -1;             ///< CPU of the RT thread, -1 (none) or >= 0
  bool allow_non_rt = false;
  double paced_read_timeout_s = NAN;  ///< [s], > 0; NaN = 1.5·period_s
  std::int64_t jitter_bin_ns = 10000;
  std::int64_t log_ring_capacity = 65536;  ///< >= 16
};

/// [log].
struct LogSettings {
  std::string dir = ".";
  LogFormat format = LogFormat::kHdf5;
  bool autostart = false;
  double flush_interval_s = 1.0;            ///< in (0, 60]
  std::int64_t group = -1;                  ///< gid of the log files (-1: the daemon's group)
  std::int64_t reserve_bytes = 256 * 1024;  ///< space kept free next to an open log [bytes]
};

/// The directory of the default control socket: owned by the daemon's user, created 0750 if
/// missing (world-writable folders such as /tmp let a local user squat the socket name).
inline constexpr const char* kDefaultSocketDir = "/run/activeseat";
/// The default [control].socket.
inline constexpr const char* kDefaultControlSocket = "/run/activeseat/activeseatd.sock";

/// [control].
struct ControlSettings {
  std::string socket;            ///< resolved path (default kDefaultControlSocket)
  std::string controller_dir;    ///< load_controller reads only files in it (default: the
                                 ///< directory of controller_file)
  double idle_timeout_s = 10.0;  ///< a connection without a request for this long is closed
  std::vector<std::int64_t> allowed_uids;
  std::vector<std::int64_t> allowed_gids;
  bool allow_owner = true;
  bool allow_root = true;
  bool allow_uncertified = false;  ///< arm a controller with CertifiedLevel 0 (logged)
};

/// A parsed and validated daemon configuration.
struct DaemonConfig {
  std::string origin;  ///< the file name (or "<string>")
  std::string text;    ///< the TOML text as read (logged into the telemetry metadata)
  BackendKind backend = BackendKind::kSim;
  std::string controller_path;      ///< resolved path of controller_file
  ControllerFile controller;        ///< its parsed content
  std::string controller_text;      ///< its text
  SimBackendConfig sim;             ///< [sim] (sample_time_s = rt.period_s, calibration below)
  std::string sim_params_file;      ///< resolved [sim] params_file ("" = paper nominal defaults)
  double sim_sine_hz = 2.0;         ///< [sim] platform sine frequency [Hz]
  double sim_sine_amplitude_m = 0;  ///< [sim] platform sine amplitude [m]
  UdpBackendConfig udp;             ///< [udp] (safe_dac_counts from the calibration)
  ComediBackendConfig comedi;       ///< [comedi] (calibration below)
  ReplayBackendConfig replay;       ///< [replay] (file resolved; calibration below)
  CalibrationConfig calibration;
  SupervisorConfig supervisor;  ///< sample_time_s = rt.period_s
  RtSettings rt;
  RtLoopConfig loop;  ///< derived from rt
  LogSettings log;
  ControlSettings control;
};

/// Parses and validates `toml` (relative paths against `base_dir`); the controller file is
/// loaded and validated too. Throws ConfigError naming "<origin>: <dotted key>" and the value.
DaemonConfig ParseDaemonConfig(const std::string& toml, const std::string& origin,
                               const std::string& base_dir);

/// Reads `path` and ParseDaemonConfig (base_dir = the file's directory). Throws ConfigError.
DaemonConfig LoadDaemonConfig(const std::string& path);

/// Largest |gain| a rig controller may have [V per SI unit of its state]: the synthesis gives
/// |K_i| ≤ 100 for this seat; at 1e5 V/m a 1 µm sensor step already commands 0.1 V.
constexpr double kMaxRigGain = 1e5;
/// Largest stroke limit of the supervisor [m]: a seat suspension's stroke is at most a few
/// hundred millimetres (the paper's seat: ±40 mm, end stops at ±45 mm).
constexpr double kMaxRigStrokeM = 0.5;

/// The DAC's symmetric command range [V]: min(|dac_min_counts|,
/// dac_max_counts)·dac_volts_per_count.
double DacFullScaleV(const OutputCalibration& output);

/// Physical bounds a controller must meet to drive the rig (ConfigError naming the key, e.g.
/// `controller.K[1]`): finite gains and schedule gains within ±kMaxRigGain, u_max_V within the
/// DAC's range, friction_compensation_V ≤ u_max_V.
void CheckRigController(const AdaptiveWeightedConfig& c, const OutputCalibration& output);

/// True if the backend drives real hardware: comedi, or udp to a non-loopback address.
bool DrivesRealHardware(const DaemonConfig& config);

}  // namespace activeseat
