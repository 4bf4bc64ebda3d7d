// The telemetry writer of the rig daemon: drains the RT loop's LogRing on its own thread into
// HDF5 or CSV files in the rig-log layout of python/activeseat/io.py (schema "plant").
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/utc_time.hpp"
#include "device/daemon_config.hpp"
#include "device/log_ring.hpp"
#include "device/rt_loop.hpp"
#include "device/telemetry_file.hpp"

namespace activeseat {

/// Loop statistics computed by the writer from every record it drained (so they can be read from
/// any thread), plus the ring's overflow count.
struct TelemetryStats {
  std::uint64_t cycles = 0;          ///< records drained
  std::uint64_t overrun_events = 0;  ///< records with missed_cycles > 0
  std::uint64_t missed_cycles = 0;   ///< sum of missed_cycles
  std::uint64_t no_new_sample = 0;
  std::uint64_t read_errors = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t log_overflows = 0;  ///< records the ring refused since the start
  std::int64_t max_latency_ns = 0;
  std::int64_t max_exec_ns = 0;
  std::int64_t jitter_bin_ns = 10000;
  std::array<std::uint64_t, kJitterBins> jitter_histogram{};
  std::int64_t latency_p50_ns = 0;  ///< upper edge of the 1 µs bin holding the median
  std::int64_t latency_p99_ns = 0;
};

/// State of the current (or last) telemetry file.
struct TelemetryFileStatus {
  bool active = false;
  std::string path;             ///< "" if never logged
  std::uint64_t records = 0;    ///< records written to it
  std::uint64_t overflows = 0;  ///< ring overflows while it was open
  /// False once a write to the file failed (ENOSPC, EFBIG, EIO, ...): the file is incomplete,
  /// `error` says what failed, rows drained after the failure are dropped (`dropped`) and not
  /// counted in `records`. Rows counted before the failure may still be partly lost in the
  /// HDF5/stdio buffers that could not be written.
  bool ok = true;
  std::string error;
  std::uint64_t dropped = 0;
};

/// Drains a LogRing<LogRecord> on a writer thread, all the time (records are counted into the
/// statistics even when no file is open); while a file is open every drained record goes to it
/// (a TelemetryFile: rows buffered in memory and flushed every flush_interval_s, or sooner once
/// 16384 rows wait, each flush leaving the file loadable with `records` = its rows). Never
/// silently lossy: ring overflows are counted (stats, status, the file's metadata
/// `log_overflows`); a failed or refused write (full disk, low space, EFBIG, ...) marks the file
/// failed (status ok = false, `error`; metadata complete = false, write_error, rows_dropped; one
/// line on the error stream; log_failed() stays true). Events: at most 256 per file (each cut to
/// 512 bytes; the rest counted in `events_dropped`). Locks: file operations (I/O) hold their own
/// mutex; status, stats and AddEvent never wait for the disk. Not RT code: the RT thread only
/// pushes to the ring.
class TelemetryWriter {
 public:
  /// `ring` must outlive the writer. `period_s` is the loop period (the time column).
  TelemetryWriter(LogRing<LogRecord>& ring, double period_s, std::int64_t jitter_bin_ns,
                  double flush_interval_s);
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  /// Starts the writer thread.
  void Start();
  /// Drains the ring to its end, closes any open file and joins the thread.
  void Stop();

  /// Opens `path` in `format`; `metadata` is a JSON object text merged into the file's metadata
  /// (config, controller text, version, ...). Records drained after this call go into the file.
  /// Throws ConfigError("path", ...) if a file is already open or the file cannot be created.
  void Open(const std::string& path, LogFormat format, const std::string& metadata_json);
  /// Drains the ring, writes everything, closes the file; returns its final status. A no-op
  /// (active = false) if no file is open.
  TelemetryFileStatus Close();

  /// Appends an event line (UTC time added) to the daemon's event list; events that happen while
  /// a file is open go into its metadata `events`. Thread-safe.
  void AddEvent(const std::string& text);

  TelemetryFileStatus file_status() const;
  TelemetryStats stats() const;
  /// Sticky: true once any log file of this writer had a write failure (also after it was
  /// closed); log_error() is the first failure's message.
  bool log_failed() const;
  std::string log_error() const;
  /// Permissions and space reserve of the files opened from now on.
  void SetFileOptions(const TelemetryFileOptions& options);
  /// Where write failures are reported (one line each; default stderr).
  void SetErrorStream(std::FILE* errors);

  /// The newest drained record; false if none yet.
  bool latest(LogRecord* out) const;

 private:
  struct File {
    std::unique_ptr<TelemetryFile> f;
    nlohmann::json meta;         // the metadata at open
    std::uint64_t appended = 0;  // rows drained into the file (written or buffered)
    std::uint64_t overflows_at_open = 0;
    std::string error;  // the reported failure
    bool reported = false;
    std::chrono::steady_clock::time_point last_flush;
  };
  void Loop();
  void DrainLocked();                         // requires file_mu_
  void CountLocked(const LogRecord& r);       // requires mu_
  void CloseLocked(TelemetryFileStatus* st);  // requires file_mu_
  nlohmann::json MetaLocked() const;          // requires file_mu_
  void ReportFailureLocked();                 // requires file_mu_
  void UpdateStatusLocked();                  // requires file_mu_

  LogRing<LogRecord>& ring_;
  const double period_s_;
  const double flush_interval_s_;
  // Lock order: file_mu_, then mu_ or events_mu_.
  std::mutex file_mu_;     // file_, last_, options_ (held during file I/O)
  mutable std::mutex mu_;  // stats, status snapshot, failure flag (never held during I/O)
  mutable std::mutex events_mu_;
  std::condition_variable cv_;
  std::thread thread_;
  bool running_ = false;
  bool stop_ = false;
  std::unique_ptr<File> file_;
  TelemetryFileOptions options_;
  TelemetryFileStatus last_;
  TelemetryFileStatus status_;
  std::uint64_t status_overflow_base_ = 0;  // ring overflows at the open file's Open
  bool failed_ = false;
  std::string error_;
  std::FILE* errors_ = stderr;
  std::vector<std::string> events_;  // of the open file
  std::uint64_t events_dropped_ = 0;
  bool events_open_ = false;
  TelemetryStats stats_;
  std::vector<std::uint64_t> fine_hist_;  // 1 µs bins of latency_ns
  bool have_latest_ = false;
  LogRecord latest_;
  LogRecord batch_[256];
};

/// Turns off the HDF5 library's clean-up at process exit (H5dont_atexit; call before any other
/// HDF5 use). After a failed write the library's exit handler retries closing the failed file
/// and crashes (HDF5 1.10); the writer closes its files itself.
void DisableHdf5CleanupAtExit();

}  // namespace activeseat
