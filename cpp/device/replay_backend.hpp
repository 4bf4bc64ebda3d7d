// The `replay` backend: a recorded rig log played back as sensor samples.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "device/calibration.hpp"
#include "device/io_backend.hpp"

namespace toml {
inline namespace v3 {
class table;  // toml++ 3.x (Debian 12: 3.3, Debian 13: 3.4); checked in the .cpp
}  // namespace v3
}  // namespace toml

namespace activeseat {

/// Settings of ReplayBackend (TOML table `[replay]`, see ParseReplayBackendConfig).
struct ReplayBackendConfig {
  /// The log file: ".csv", ".h5" or ".hdf5" in the layouts of python/activeseat/io.py, non-empty.
  std::string file;
  /// At the end of the log: true = start again at start_offset_s (sequence numbers keep
  /// advancing), false (default) = stop (see ReplayBackend for what the loop then sees).
  bool loop = false;
  /// Time into the log of the first replayed sample [s], finite, >= 0 and not after the last
  /// sample; the first sample at or after time[0] + start_offset_s. Default 0.
  double start_offset_s = 0.0;
  /// The loop period the log must have been sampled at [s]; NaN (default) = accept the log's.
  /// Otherwise finite and > 0, and the log's mean period must agree to 1e-4 relative.
  double sample_time_s = NAN;
  /// Log column per sensor channel, SensorChannel order. Defaults are the io.py names
  /// (platform_displacement, seat_displacement, seat_acceleration, driver_acceleration). An empty
  /// name: the channel is not replayed (its sample is invalid, NaN after calibration). If the
  /// seat channel's column is absent but the log has "deformation", x_s = x_b + x is replayed.
  std::array<std::string, kNumSensorChannels> columns = DefaultColumns();
  /// Column of the device sequence numbers (non-negative integers below 2^32, never decreasing),
  /// used when the log has it; otherwise sequence numbers are counted from 0. A row repeating the
  /// previous row's number (a cycle of the logged loop without a new sample, as activeseatd logs
  /// them) is replayed as a read without a new sample. Default "sequence" (activeseatd's name).
  std::string sequence_column = "sequence";
  /// The rig's calibration (the daemon's `[calibration]` table, not parsed from
  /// `[replay]`): logged SI values become SensorSample::raw_counts through
  /// Calibration::ToCounts, as in the sim backend.
  CalibrationConfig calibration;

  static std::array<std::string, kNumSensorChannels> DefaultColumns();
};

/// Throws ConfigError naming the first invalid field (the file's content is checked in
/// configure).
void Validate(const ReplayBackendConfig& config);

/// Parses the TOML table of the replay backend (`[replay]`); `prefix` (e.g.
/// "replay") is prepended to the field names of the errors. Keys: file (string), loop
/// (bool), start_offset_s and sample_time_s (numbers), sequence_column (string) and a sub-table
/// columns {platform_displacement, seat_displacement, seat_acceleration, driver_acceleration:
/// strings}. Absent keys keep the defaults; unknown keys, wrong types and invalid values throw
/// ConfigError naming the key (e.g. "replay.start_offset_s"). The result's calibration is
/// the default: the caller sets it from the rig's calibration.
ReplayBackendConfig ParseReplayBackendConfig(const toml::table& table, std::string_view prefix);

/// Plays a recorded log back through the IoBackend interface. Configure reads the whole log
/// (log_reader.hpp) and converts it to ADC counts (Calibration::ToCounts of the logged SI values;
/// a NaN value becomes counts the calibration reads as invalid), so the cycle only copies. The
/// log's time column must be strictly increasing and uniformly sampled (every step within 0.1 % of
/// the median step: CSV times carry 9 significant digits); its period, the mean step, is
/// sample_time_s().
///
/// Each read() replays the next log row and delivers its sample (self-paced: caps().paces_loop is
/// false, the RT loop's clock sets the pace, so at the log's rate when the loop period equals the
/// log's): seq from the sequence column (offset on every lap so that it keeps increasing) or
/// counted, t_device_ns = (time − time of the first replayed sample) + laps·duration, raw_counts
/// from the log, status kStatusDriveEnabled while a write enabled the drive. A row whose logged
/// sequence number repeats the previous one returns ReadStatus::kNoNewSample (the sample
/// untouched), so a daemon log with missed samples replays with the same misses.
///
/// End of the log without `loop`: finished() becomes true as soon as the last row has been
/// replayed; every further read returns ReadStatus::kNoNewSample and leaves the sample
/// untouched, like a device that has stopped sampling (a fault, not a clean end). The
/// supervisor sees that as staleness: it latches kFaultStale after max_missed_samples + 1 cycles
/// (safe output in that cycle). A daemon that wants a clean end polls finished() and stops.
///
/// Writes are accepted in kActive and counted (writes(), last_command()) but drive nothing.
/// read, write and write_safe are RT-safe (noexcept, no allocation: all memory is allocated in
/// configure).
class ReplayBackend final : public IoBackend {
 public:
  /// Validates `config` (ConfigError naming the field).
  explicit ReplayBackend(const ReplayBackendConfig& config);

  /// Reads and converts the log now (configure does it otherwise). Throws ConfigError whose
  /// field is the file path and whose message names the column (missing column, bad time base,
  /// bad sequence numbers, start offset beyond the end, period mismatch) or the parse problem, so
  /// a daemon can reject a bad replay file when it loads its config. Not RT-safe.
  void Load();

  ReadStatus read(SensorSample& sample, std::int64_t timeout_ns) noexcept override;
  WriteStatus write(const Command& command) noexcept override;
  WriteStatus write_safe() noexcept override;
  BackendCapabilities caps() const noexcept override { return {false, false}; }
  std::string name() const override { return "replay"; }

  /// The log's sample period [s] (after configure).
  double sample_time_s() const noexcept { return period_s_; }
  /// Samples replayed per lap (after configure): from the start offset to the end of the log.
  std::size_t samples_per_lap() const noexcept { return n_; }
  /// Samples delivered so far (reads that returned kOk).
  std::uint64_t samples() const noexcept { return delivered_; }
  /// Log rows replayed so far (one per read until the end, including rows without a new sample).
  std::uint64_t rows() const noexcept { return rows_; }
  /// Completed laps.
  std::uint64_t laps() const noexcept { return laps_; }
  /// True once the last row was replayed without `loop`.
  bool finished() const noexcept { return finished_; }
  std::uint64_t writes() const noexcept { return writes_; }            ///< accepted write() calls
  std::uint64_t safe_writes() const noexcept { return safe_writes_; }  ///< write_safe() calls
  const Command& last_command() const noexcept { return last_; }       ///< the latest write()
  /// The metadata JSON text of the log (after configure).
  const std::string& metadata_json() const noexcept { return metadata_; }

 protected:
  BackendResult OnConfigure() override;
  BackendResult OnActivate() override;
  BackendResult OnDeactivate() override;
  BackendResult OnShutdown() override;

 private:
  ReplayBackendConfig cfg_;
  Calibration cal_;
  // The replayed part of the log, row-major: counts_[i][c], seq_[i], t_ns_[i].
  std::vector<std::array<std::int32_t, kNumSensorChannels>> counts_;
  std::vector<std::uint32_t> seq_;
  std::vector<std::uint8_t> fresh_;  // 0: the row repeats the previous sequence number
  std::vector<std::int64_t> t_ns_;
  std::string metadata_;
  bool loaded_ = false;
  double period_s_ = 0.0;
  std::int64_t lap_ns_ = 0;    // duration of one lap (n·T)
  std::uint32_t lap_seq_ = 0;  // sequence advance per lap
  std::size_t n_ = 0;
  std::size_t next_ = 0;
  std::uint64_t laps_ = 0;
  std::uint64_t rows_ = 0;
  std::uint64_t delivered_ = 0;
  bool finished_ = false;
  bool enabled_ = false;
  std::uint64_t writes_ = 0;
  std::uint64_t safe_writes_ = 0;
  Command last_;
};

}  // namespace activeseat
