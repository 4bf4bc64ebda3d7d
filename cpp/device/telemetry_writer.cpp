#include "device/telemetry_writer.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <numeric>

#include "common/config_error.hpp"

namespace activeseat {

namespace {

using json = nlohmann::json;

double D(std::uint64_t v) { return static_cast<double>(v); }
double D(std::int64_t v) { return static_cast<double>(v); }

constexpr std::size_t kFineBins = 20000;  // 1 µs bins up to 20 ms, the last one open-ended
constexpr std::size_t kChunkRows = 4096;

}  // namespace

void DisableHdf5CleanupAtExit() { H5dont_atexit(); }

std::string UtcNowIso() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

const std::vector<TelemetryColumn>& TelemetryColumns() {
  using R = LogRecord;
  static const std::vector<TelemetryColumn> cols = {
      {"time", "s", [](const R& r, double T) { return D(r.cycle + r.missed_total) * T; }},
      {"deformation", "m", [](const R& r, double) { return r.sample.stroke_m(); }},
      {"platform_displacement", "m",
       [](const R& r, double) { return r.sample.platform_displacement_m; }},
      {"seat_displacement", "m", [](const R& r, double) { return r.sample.seat_displacement_m; }},
      {"seat_acceleration", "m/s²",
       [](const R& r, double) { return r.sample.seat_acceleration_m_per_s2; }},
      {"driver_acceleration", "m/s²",
       [](const R& r, double) { return r.sample.driver_acceleration_m_per_s2; }},
      {"command", "V", [](const R& r, double) { return r.command.command_V; }},
      {"cycle", "1", [](const R& r, double) { return D(r.cycle); }},
      {"sequence", "1", [](const R& r, double) { return D(std::uint64_t{r.sample.seq}); }},
      {"t_scheduled_ns", "ns", [](const R& r, double) { return D(r.t_scheduled_ns); }},
      {"t_wake_ns", "ns", [](const R& r, double) { return D(r.t_wake_ns); }},
      {"t_host_ns", "ns", [](const R& r, double) { return D(r.sample.t_host_ns); }},
      {"t_device_ns", "ns", [](const R& r, double) { return D(r.sample.t_device_ns); }},
      {"latency_ns", "ns", [](const R& r, double) { return D(r.latency_ns); }},
      {"exec_ns", "ns", [](const R& r, double) { return D(r.prev_exec_ns); }},
      {"missed_cycles", "1",
       [](const R& r, double) { return static_cast<double>(r.missed_cycles); }},
      {"read_status", "1",
       [](const R& r, double) { return static_cast<double>(static_cast<int>(r.read_status)); }},
      {"write_status", "1",
       [](const R& r, double) { return static_cast<double>(static_cast<int>(r.write_status)); }},
      {"sample_status", "1", [](const R& r, double) { return D(std::uint64_t{r.sample.status}); }},
      {"last_command_seq", "1",
       [](const R& r, double) { return D(std::uint64_t{r.sample.last_command_seq}); }},
      {"drive_enable", "1", [](const R& r, double) { return r.command.drive_enable ? 1.0 : 0.0; }},
      {"dac_counts", "1",
       [](const R& r, double) { return static_cast<double>(r.command.dac_counts); }},
      {"supervisor_state", "1",
       [](const R& r, double) { return static_cast<double>(static_cast<int>(r.state)); }},
      {"faults", "1", [](const R& r, double) { return D(std::uint64_t{r.faults}); }},
      {"latched_faults", "1",
       [](const R& r, double) { return D(std::uint64_t{r.latched_faults}); }},
      {"ramp_gain", "1", [](const R& r, double) { return r.ramp_gain; }},
      {"controller_command", "V", [](const R& r, double) { return r.controller_command_V; }},
      {"controller_status", "1",
       [](const R& r, double) {
         return static_cast<double>(static_cast<int>(r.controller_status));
       }},
      {"rho", "1", [](const R& r, double) { return r.controller_rho; }},
      {"controller_deformation_rate", "m/s",
       [](const R& r, double) { return r.controller_signals.deformation_rate_m_per_s; }},
      {"controller_acceleration", "m/s²",
       [](const R& r, double) { return r.controller_signals.acceleration_m_per_s2; }},
      {"controller_x3", "m/s²",
       [](const R& r, double) { return r.controller_signals.x3_m_per_s2; }},
      {"controller_x4", "m", [](const R& r, double) { return r.controller_signals.x4_m; }},
      {"controller_command_unsaturated", "V",
       [](const R& r, double) { return r.controller_signals.command_unsaturated_V; }},
      {"controller_enable_gain", "1",
       [](const R& r, double) { return r.controller_signals.enable_gain; }},
  };
  return cols;
}

// ---- Files ------------------------------------------------------------------------------------

struct TelemetryWriter::File {
  LogFormat format = LogFormat::kHdf5;
  std::string path;
  json meta;
  std::uint64_t records = 0;
  std::uint64_t overflows_at_open = 0;
  bool failed = false;        // a write to this file failed: rows after it are dropped, not counted
  std::string error;          // the first failure
  std::uint64_t dropped = 0;  // rows not in the file because of the failure
  std::uint64_t durable = 0;  // rows in the file at the last successful flush
  std::chrono::steady_clock::time_point last_flush;
  // HDF5
  hid_t file = -1;
  hid_t group = -1;
  std::vector<hid_t> datasets;
  std::vector<std::vector<double>> buffers;
  std::uint64_t written = 0;  // rows in the datasets
  // CSV
  std::FILE* part = nullptr;
  std::string part_path;

  ~File() { CloseHandles(); }
  /// Closes every handle; false if closing the HDF5 file or the part file failed (the last
  /// buffered data did not reach the disk).
  bool CloseHandles() {
    bool ok = true;
    for (hid_t& d : datasets)
      if (d >= 0) {
        ok = H5Dclose(d) >= 0 && ok;
        d = -1;
      }
    if (group >= 0) ok = H5Gclose(group) >= 0 && ok;
    group = -1;
    if (file >= 0) ok = H5Fclose(file) >= 0 && ok;
    file = -1;
    if (part) ok = std::fclose(part) == 0 && ok;
    part = nullptr;
    return ok;
  }
};

namespace {

// Writes (or replaces) a scalar UTF-8 string attribute; false on any failure. A replacement is
// written under a temporary name first and renamed over the old one only once it is complete,
// so a failure leaves the old attribute in place.
bool WriteStringAttribute(hid_t obj, const char* name, const std::string& value) {
  const bool replace = H5Aexists(obj, name) > 0;
  const std::string tmp = std::string(name) + ".new";
  if (H5Aexists(obj, tmp.c_str()) > 0) H5Adelete(obj, tmp.c_str());
  const char* target = replace ? tmp.c_str() : name;
  const hid_t type = H5Tcopy(H5T_C_S1);
  bool ok = type >= 0 && H5Tset_size(type, std::max<std::size_t>(1, value.size())) >= 0 &&
            H5Tset_cset(type, H5T_CSET_UTF8) >= 0;
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr =
      ok && space >= 0 ? H5Acreate2(obj, target, type, space, H5P_DEFAULT, H5P_DEFAULT) : -1;
  ok = attr >= 0 && H5Awrite(attr, type, value.c_str()) >= 0;
  if (attr >= 0) ok = H5Aclose(attr) >= 0 && ok;
  if (space >= 0) H5Sclose(space);
  if (type >= 0) H5Tclose(type);
  if (!ok) {
    if (replace && H5Aexists(obj, tmp.c_str()) > 0) H5Adelete(obj, tmp.c_str());
    return false;
  }
  if (replace) ok = H5Adelete(obj, name) >= 0 && H5Arename(obj, tmp.c_str(), name) >= 0;
  return ok;
}

bool FlushHdf5Rows(TelemetryWriter* /*unused*/, std::uint64_t* written,
                   std::vector<hid_t>& datasets, std::vector<std::vector<double>>& buffers) {
  const std::size_t k = buffers.empty() ? 0 : buffers[0].size();
  if (k == 0) return true;
  bool ok = true;
  for (std::size_t c = 0; c < datasets.size(); ++c) {
    const hsize_t size[1] = {static_cast<hsize_t>(*written + k)};
    ok = ok && H5Dset_extent(datasets[c], size) >= 0;
    const hid_t fspace = ok ? H5Dget_space(datasets[c]) : -1;
    const hsize_t start[1] = {static_cast<hsize_t>(*written)};
    const hsize_t count[1] = {static_cast<hsize_t>(k)};
    ok = ok && fspace >= 0 &&
         H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr) >= 0;
    const hid_t mspace = H5Screate_simple(1, count, nullptr);
    ok = ok && H5Dwrite(datasets[c], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT,
                        buffers[c].data()) >= 0;
    H5Sclose(mspace);
    if (fspace >= 0) H5Sclose(fspace);
    buffers[c].clear();
  }
  *written += k;
  return ok;
}

}  // namespace

TelemetryWriter::TelemetryWriter(LogRing<LogRecord>& ring, double period_s,
                                 std::int64_t jitter_bin_ns, double flush_interval_s)
    : ring_(ring), period_s_(period_s), flush_interval_s_(flush_interval_s) {
  RequirePositive("period_s", period_s);
  RequirePositive("flush_interval_s", flush_interval_s);
  if (jitter_bin_ns < 1) throw ConfigError("jitter_bin_ns", "must be >= 1");
  stats_.jitter_bin_ns = jitter_bin_ns;
  fine_hist_.assign(kFineBins, 0);
}

TelemetryWriter::~TelemetryWriter() { Stop(); }

void TelemetryWriter::Start() {
  std::lock_guard<std::mutex> lk(mu_);
  if (running_) return;
  running_ = true;
  stop_ = false;
  thread_ = std::thread([this] { Loop(); });
}

void TelemetryWriter::Stop() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (!running_) {
      if (file_) {
        DrainLocked();
        TelemetryFileStatus st;
        CloseLocked(&st);
      }
      return;
    }
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
  std::lock_guard<std::mutex> lk(mu_);
  running_ = false;
  DrainLocked();
  if (file_) {
    TelemetryFileStatus st;
    CloseLocked(&st);
  }
}

void TelemetryWriter::Loop() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // per thread: failures are reported, not printed
  std::unique_lock<std::mutex> lk(mu_);
  while (!stop_) {
    DrainLocked();
    if (file_ && std::chrono::steady_clock::now() - file_->last_flush >
                     std::chrono::duration<double>(flush_interval_s_)) {
      if (!file_->failed) {
        if (file_->format == LogFormat::kHdf5) {
          if (!FlushHdf5Rows(nullptr, &file_->written, file_->datasets, file_->buffers))
            FailLocked("writing rows");
          else if (H5Fflush(file_->file, H5F_SCOPE_GLOBAL) < 0)
            FailLocked("flushing the HDF5 file");
          else
            file_->durable = file_->records;
        } else if (std::fflush(file_->part) != 0) {
          FailLocked(std::string("writing ") + file_->part_path + ": " + std::strerror(errno));
        } else {
          file_->durable = file_->records;
        }
      }
      file_->last_flush = std::chrono::steady_clock::now();
    }
    // A short wait: the ring holds log_ring_capacity records (>= 16 cycles at the loop rate).
    cv_.wait_for(lk, std::chrono::milliseconds(2));
  }
}

void TelemetryWriter::DrainLocked() {
  const auto& cols = TelemetryColumns();
  for (;;) {
    std::size_t n = 0;
    while (n < std::size(batch_) && ring_.pop(batch_[n])) ++n;
    if (n == 0) break;
    for (std::size_t i = 0; i < n; ++i) {
      const LogRecord& r = batch_[i];
      ++stats_.cycles;
      if (r.missed_cycles > 0) {
        ++stats_.overrun_events;
        stats_.missed_cycles += static_cast<std::uint64_t>(r.missed_cycles);
      }
      if (r.read_status == ReadStatus::kNoNewSample)
        ++stats_.no_new_sample;
      else if (r.read_status != ReadStatus::kOk)
        ++stats_.read_errors;
      if (r.write_status != WriteStatus::kOk) ++stats_.write_errors;
      stats_.max_latency_ns = std::max(stats_.max_latency_ns, r.latency_ns);
      stats_.max_exec_ns = std::max(stats_.max_exec_ns, r.prev_exec_ns);
      const std::int64_t lat = std::max<std::int64_t>(0, r.latency_ns);
      ++stats_.jitter_histogram[static_cast<std::size_t>(
          std::min<std::int64_t>(lat / stats_.jitter_bin_ns, kJitterBins - 1))];
      ++fine_hist_[static_cast<std::size_t>(
          std::min<std::int64_t>(lat / 1000, static_cast<std::int64_t>(kFineBins) - 1))];
      if (file_ && file_->failed) {
        ++file_->dropped;
      } else if (file_) {
        if (file_->format == LogFormat::kHdf5) {
          for (std::size_t c = 0; c < cols.size(); ++c)
            file_->buffers[c].push_back(cols[c].value(r, period_s_));
          ++file_->records;
          if (file_->buffers[0].size() >= kChunkRows &&
              !FlushHdf5Rows(nullptr, &file_->written, file_->datasets, file_->buffers))
            FailLocked("writing rows");
        } else {
          char buf[64];
          bool ok = true;
          for (std::size_t c = 0; c < cols.size(); ++c) {
            std::snprintf(buf, sizeof buf, c + 1 < cols.size() ? "%.17g," : "%.17g\n",
                          cols[c].value(r, period_s_));
            ok = std::fputs(buf, file_->part) >= 0 && ok;
          }
          if (ok) {
            ++file_->records;
          } else {
            ++file_->dropped;
            FailLocked(std::string("writing ") + file_->part_path + ": " + std::strerror(errno));
          }
        }
      }
    }
    latest_ = batch_[n - 1];
    have_latest_ = true;
  }
  stats_.log_overflows = ring_.overflows();
}

void TelemetryWriter::Open(const std::string& path, LogFormat format,
                           const std::string& metadata_json) {
  std::lock_guard<std::mutex> lk(mu_);
  if (file_)
    throw ConfigError("path", "= \"" + path + "\" (a log is already open: " + file_->path + ")");
  json extra = json::object();
  if (!metadata_json.empty()) {
    extra = json::parse(metadata_json, nullptr, false);
    if (!extra.is_object()) throw ConfigError("metadata", "is not a JSON object");
  }
  struct stat sb {};
  if (::lstat(path.c_str(), &sb) == 0)
    throw ConfigError("path", "= \"" + path + "\" (exists; logs are never overwritten)");
  DrainLocked();  // records before this call do not belong to the file
  auto f = std::make_unique<File>();
  f->format = format;
  f->path = path;
  f->overflows_at_open = ring_.overflows();
  const auto& cols = TelemetryColumns();
  json meta = extra;
  meta["schema"] = "plant";
  meta["format_version"] = 1;
  meta["sample_rate_hz"] = 1.0 / period_s_;
  json names = json::array(), units = json::object();
  for (const auto& c : cols) {
    names.push_back(c.name);
    units[c.name] = c.unit;
  }
  meta["columns"] = names;
  meta["units"] = units;
  if (!meta.contains("start_utc")) meta["start_utc"] = UtcNowIso();
  meta["log_overflows"] = 0;
  meta["records"] = 0;
  meta["complete"] = false;
  f->meta = meta;
  if (format == LogFormat::kHdf5) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    // File format of HDF5 1.8 (readable by every h5py 3.x): attributes larger than 64 KiB go
    // to dense storage, so the metadata (config, controller file, events) has no size cap.
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18);
    f->file = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl);  // never overwrites
    H5Pclose(fapl);
    if (f->file < 0) throw ConfigError("path", "= \"" + path + "\" (cannot create the HDF5 file)");
    f->group = H5Gcreate2(f->file, "signals", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (f->group < 0) throw ConfigError("path", "= \"" + path + "\" (cannot create /signals)");
    const hsize_t dims[1] = {0}, maxdims[1] = {H5S_UNLIMITED}, chunk[1] = {kChunkRows};
    for (const auto& c : cols) {
      const hid_t space = H5Screate_simple(1, dims, maxdims);
      const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(dcpl, 1, chunk);
      const hid_t ds =
          H5Dcreate2(f->group, c.name, H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      H5Pclose(dcpl);
      H5Sclose(space);
      if (ds < 0)
        throw ConfigError("path", "= \"" + path + "\" (cannot create /signals/" + c.name + ")");
      f->datasets.push_back(ds);
      if (!WriteStringAttribute(ds, "unit", c.unit))
        throw ConfigError("path", "= \"" + path + "\" (cannot write /signals/" + c.name + " unit)");
      f->buffers.emplace_back();
      f->buffers.back().reserve(kChunkRows);
    }
    if (!WriteStringAttribute(f->file, "metadata", meta.dump()) ||
        H5Fflush(f->file, H5F_SCOPE_GLOBAL) < 0)
      throw ConfigError("path", "= \"" + path + "\" (cannot write the metadata)");
  } else {
    f->part_path = path + ".part";
    const int fd = ::open(f->part_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    f->part = fd >= 0 ? ::fdopen(fd, "w") : nullptr;
    if (fd >= 0 && !f->part) ::close(fd);
    if (!f->part)
      throw ConfigError("path", "= \"" + path + "\" (cannot create " + f->part_path + ": " +
                                    std::strerror(errno) + ")");
  }
  f->last_flush = std::chrono::steady_clock::now();
  events_.clear();
  file_ = std::move(f);
  last_ = TelemetryFileStatus{};
  last_.active = true;
  last_.path = path;
}

void TelemetryWriter::FailLocked(const std::string& what) {
  if (!file_ || file_->failed) return;
  file_->failed = true;
  // Rows since the last successful flush may be lost in the library's buffers: only the rows
  // known to be in the file count as written.
  file_->dropped += file_->records - file_->durable;
  file_->records = file_->durable;
  file_->error = "telemetry: " + what + " of " + file_->path +
                 " failed; the log is incomplete (rows from now on are dropped)";
  failed_ = true;
  if (error_.empty()) error_ = file_->error;
  std::fprintf(errors_, "activeseatd: error: %s\n", file_->error.c_str());
  std::fflush(errors_);
  AddEventLocked(file_->error);
}

void TelemetryWriter::CloseLocked(TelemetryFileStatus* st) {
  File& f = *file_;
  const std::uint64_t overflows = ring_.overflows() - f.overflows_at_open;
  if (f.format == LogFormat::kHdf5 && !f.failed) {
    if (!FlushHdf5Rows(nullptr, &f.written, f.datasets, f.buffers)) FailLocked("writing rows");
  } else if (f.format == LogFormat::kCsv && !f.failed && std::fflush(f.part) != 0) {
    FailLocked("writing " + f.part_path + ": " + std::strerror(errno));
  }
  // Events of the failure (if any) are in events_ now, before the metadata is written.
  f.meta["records"] = f.records;
  f.meta["log_overflows"] = overflows;
  f.meta["end_utc"] = UtcNowIso();
  f.meta["events"] = events_;
  f.meta["complete"] = !f.failed;
  if (f.failed) {
    f.meta["write_error"] = f.error;
    f.meta["rows_dropped"] = f.dropped;
  }
  std::string late_error;  // a failure the file itself cannot record
  if (f.format == LogFormat::kHdf5) {
    if (!WriteStringAttribute(f.file, "metadata", f.meta.dump()))
      late_error = "writing the metadata attribute";
    if (!f.CloseHandles() && late_error.empty()) late_error = "closing the HDF5 file";
  } else {
    bool ok = f.CloseHandles();
    if (!ok) late_error = "writing " + f.part_path + ": " + std::strerror(errno);
    const std::string tmp = f.path + ".tmp";
    const int fd = ok ? ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644) : -1;
    std::FILE* out = fd >= 0 ? ::fdopen(fd, "w") : nullptr;
    if (fd >= 0 && !out) ::close(fd);
    std::FILE* in = ok ? std::fopen(f.part_path.c_str(), "r") : nullptr;
    if (ok && (!out || !in)) {
      ok = false;
      late_error = "creating " + tmp + ": " + std::strerror(errno);
    }
    if (ok) {
      for (auto it = f.meta.begin(); it != f.meta.end(); ++it)
        ok =
            std::fprintf(out, "# %s = %s\n", it.key().c_str(), it.value().dump().c_str()) > 0 && ok;
      const auto& cols = TelemetryColumns();
      for (std::size_t c = 0; c < cols.size(); ++c)
        ok = std::fprintf(out, c + 1 < cols.size() ? "%s," : "%s\n", cols[c].name) > 0 && ok;
      char buf[65536];
      std::size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, in)) > 0)
        ok = ok && std::fwrite(buf, 1, n, out) == n;
      ok = ok && !std::ferror(in) && std::fflush(out) == 0 && ::fsync(fileno(out)) == 0;
      if (!ok) late_error = "writing " + tmp + ": " + std::strerror(errno);
    }
    if (in) std::fclose(in);
    if (out && std::fclose(out) != 0 && ok) {
      ok = false;
      late_error = "writing " + tmp + ": " + std::strerror(errno);
    }
    if (ok) {
      // link, not rename: a file that appeared at the path meanwhile is never replaced.
      if (::link(tmp.c_str(), f.path.c_str()) == 0) {
        std::remove(tmp.c_str());
        std::remove(f.part_path.c_str());
      } else {
        late_error = "moving " + tmp + " to the log path: " + std::strerror(errno);
      }
    } else if (out) {
      std::remove(tmp.c_str());  // the rows stay in the part file
    }
  }
  if (!late_error.empty()) {
    if (!f.failed)
      FailLocked(late_error);
    else {
      f.error += "; then " + late_error + " failed";
      std::fprintf(errors_, "activeseatd: error: telemetry: %s of %s failed\n", late_error.c_str(),
                   f.path.c_str());
      std::fflush(errors_);
    }
  }
  last_ = TelemetryFileStatus{};
  last_.path = f.path;
  last_.records = f.records;
  last_.overflows = overflows;
  last_.ok = !f.failed;
  last_.error = f.error;
  last_.dropped = f.dropped;
  file_.reset();
  events_.clear();
  *st = last_;
}

TelemetryFileStatus TelemetryWriter::Close() {
  std::lock_guard<std::mutex> lk(mu_);
  if (!file_) {
    TelemetryFileStatus st = last_;
    st.active = false;
    return st;
  }
  DrainLocked();
  TelemetryFileStatus st;
  CloseLocked(&st);
  return st;
}

void TelemetryWriter::AddEventLocked(const std::string& text) {
  if (file_) events_.push_back(UtcNowIso() + " " + text);
}

void TelemetryWriter::AddEvent(const std::string& text) {
  std::lock_guard<std::mutex> lk(mu_);
  AddEventLocked(text);
}

TelemetryFileStatus TelemetryWriter::file_status() const {
  std::lock_guard<std::mutex> lk(mu_);
  TelemetryFileStatus st = last_;
  if (file_) {
    st.records = file_->records;
    st.overflows = ring_.overflows() - file_->overflows_at_open;
    st.ok = !file_->failed;
    st.error = file_->error;
    st.dropped = file_->dropped;
  }
  return st;
}

TelemetryStats TelemetryWriter::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  TelemetryStats s = stats_;
  s.log_overflows = ring_.overflows();
  const std::uint64_t n = std::accumulate(fine_hist_.begin(), fine_hist_.end(), std::uint64_t{0});
  auto pct = [&](double q) -> std::int64_t {
    if (n == 0) return 0;
    const std::uint64_t target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
    std::uint64_t acc = 0;
    for (std::size_t i = 0; i < fine_hist_.size(); ++i) {
      acc += fine_hist_[i];
      if (acc >= target)
        return i + 1 == fine_hist_.size() ? s.max_latency_ns
                                          : static_cast<std::int64_t>(i + 1) * 1000;
    }
    return s.max_latency_ns;
  };
  s.latency_p50_ns = pct(0.5);
  s.latency_p99_ns = pct(0.99);
  return s;
}

bool TelemetryWriter::log_failed() const {
  std::lock_guard<std::mutex> lk(mu_);
  return failed_;
}

std::string TelemetryWriter::log_error() const {
  std::lock_guard<std::mutex> lk(mu_);
  return error_;
}

void TelemetryWriter::SetErrorStream(std::FILE* errors) {
  std::lock_guard<std::mutex> lk(mu_);
  errors_ = errors ? errors : stderr;
}

bool TelemetryWriter::latest(LogRecord* out) const {
  std::lock_guard<std::mutex> lk(mu_);
  if (!have_latest_) return false;
  *out = latest_;
  return true;
}

}  // namespace activeseat
