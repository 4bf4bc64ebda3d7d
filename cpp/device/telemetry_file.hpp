// One telemetry file of the rig daemon (HDF5 or CSV, the rig-log layout of python/activeseat/io.py)
// written so that it can always be loaded: after a full disk, a SIGKILL or a planted file name.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "device/daemon_config.hpp"
#include "device/rt_loop.hpp"

namespace activeseat {

/// One column of the telemetry file: its io.py name, SI unit and value of a record.
struct TelemetryColumn {
  const char* name;
  const char* unit;
  double (*value)(const LogRecord& r, double period_s);
};

/// The columns, in file order: time ((cycle + Σ missed cycles)·T_s, s: the cycle's slot, so
/// periods skipped by an overrun leave a gap instead of compressing the time axis), deformation
/// (x_s − x_b), platform_displacement, seat_displacement, seat_acceleration, driver_acceleration,
/// command (the command sent, V; 0 with the drive disabled), then the loop's bookkeeping (cycle,
/// sequence, timestamps [ns], latency_ns, exec_ns, missed_cycles, read_status, write_status, status
/// bits, drive_enable, dac_counts), the supervisor's (supervisor_state, faults, latched_faults,
/// ramp_gain) and the controller's (controller_command, controller_status, rho,
/// controller_deformation_rate, controller_acceleration, controller_x3, controller_x4,
/// controller_command_unsaturated, controller_enable_gain). Enum columns hold the C++ enum values
/// (docs/rig.md lists them).
const std::vector<TelemetryColumn>& TelemetryColumns();

/// How a telemetry file is created: permissions and the space it keeps in reserve.
struct TelemetryFileOptions {
  mode_t mode = 0640;                    ///< permission bits of the file
  gid_t group = static_cast<gid_t>(-1);  ///< group of the file (-1: the daemon's)
  /// Bytes kept in reserve next to the file (`<path>.reserve`, allocated at open, released
  /// before the last metadata write of a failed or closed file) and the free space every flush
  /// must leave on the file system besides its own rows.
  std::uint64_t reserve_bytes = 256 * 1024;
};

/// A telemetry file. Rows are buffered in memory and written only by Flush, which leaves the file
/// self-consistent on disk: the rows, then the metadata with `records` = the rows in the file
/// (`complete: false`), then (HDF5) H5Fflush. A SIGKILL therefore leaves a file that loads with
/// the rows up to the last flush. Before writing, Flush checks the free space (statvfs): if the
/// rows, the metadata and the reserve would not fit, it fails with "low disk space" before any
/// write, so the file never holds a half-written flush. After a failure the reserve is released
/// and the metadata (`records` = rows of the last good flush, `complete: false`, `write_error`)
/// is written once more. HDF5: `/signals/<column>` float64 chunked datasets created at their
/// final path (H5F_ACC_EXCL: never an existing file); a file whose end was not written is
/// extended (sparse) to the size its superblock says, so HDF5 can open it. CSV: the file is
/// `<path>.part` while open, starting with the `# key = <JSON>` metadata lines (the ones that
/// change are padded to a fixed width and rewritten in place: no flush or close needs to copy
/// the rows) and the header row; rows are appended with write(2) and a failed write is cut back
/// to the last flush (ftruncate). Close links the part file to `<path>` — or, if a file appeared
/// there meanwhile, to `<stem>-<n>.csv` (final_path()) — and removes the part name; if no name
/// can be linked the data stays loadable in the part file (load_log reads `.part`). Not RT code.
class TelemetryFile {
 public:
  /// Creates `path` (CSV: `path`.part); `meta` is the metadata at open. Throws ConfigError("path",
  /// ...) if the file exists or cannot be created.
  static std::unique_ptr<TelemetryFile> Create(const std::string& path, LogFormat format,
                                               const nlohmann::json& meta, double period_s,
                                               const TelemetryFileOptions& options);
  virtual ~TelemetryFile();
  TelemetryFile(const TelemetryFile&) = delete;
  TelemetryFile& operator=(const TelemetryFile&) = delete;

  /// Buffers one row (memory only).
  void Append(const LogRecord& r);
  /// Writes the buffered rows and `meta` (its `records`, `complete` are set here). False (and
  /// error()) if anything failed; the file then holds rows_written() rows and says so.
  bool Flush(nlohmann::json meta);
  /// Flushes with `meta` as the final metadata (`complete` = no failure), closes and (CSV)
  /// moves the file to its final name. False if any step failed: error() says which and where
  /// the rows are.
  bool Close(nlohmann::json meta);
  /// Marks the file failed with `why` (no more writes; the metadata is rewritten once).
  void Fail(const std::string& why, const nlohmann::json& meta);

  bool failed() const noexcept { return failed_; }
  const std::string& error() const noexcept { return error_; }
  std::uint64_t rows_written() const noexcept { return durable_; }
  std::uint64_t rows_buffered() const noexcept { return buffered_; }
  /// Where the rows are: the path, the CSV part file while open, the name the CSV was linked to.
  const std::string& final_path() const noexcept { return final_path_; }
  const std::string& path() const noexcept { return path_; }

 protected:
  TelemetryFile(std::string path, double period_s, const TelemetryFileOptions& options);
  /// Writes the buffered rows (rows_buffered() of them, in buffers_) after durable_ rows.
  virtual bool WriteRows(std::string* why) = 0;
  /// Writes the metadata (records = the argument's "records").
  virtual bool WriteMeta(const nlohmann::json& meta, std::string* why) = 0;
  /// Makes everything written so far durable in the file (HDF5: H5Fflush).
  virtual bool Sync(std::string* why) = 0;
  /// Cuts a partly written flush back to durable_ rows where the format allows it.
  virtual void Rollback() {}
  /// Called after a successful flush (the written rows are now the durable ones).
  virtual void Commit() {}
  /// Closes the handles; (CSV) moves the file to its final name. `ok`: no failure so far.
  virtual bool Finish(bool ok, std::string* why) = 0;
  /// Bytes the next flush of `rows` rows and `meta_bytes` of metadata needs on disk (estimate).
  virtual std::uint64_t BytesNeeded(std::uint64_t rows, std::uint64_t meta_bytes) const = 0;

  bool CreateReserve(std::string* why);
  void ReleaseReserve();
  bool EnoughSpace(std::uint64_t need, std::string* why) const;
  void SetFailed(const std::string& why);

  std::string path_;
  std::string final_path_;
  double period_s_;
  TelemetryFileOptions options_;
  std::vector<std::vector<double>> buffers_;  // per column
  std::uint64_t buffered_ = 0;
  std::uint64_t durable_ = 0;
  bool failed_ = false;
  std::string error_;
  std::string reserve_path_;
  bool reserve_held_ = false;
};

}  // namespace activeseat
