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

constexpr std::size_t kFineBins = 20000;  // 1 µs bins up to 20 ms, the last one open-ended
// Rows buffered in memory before a flush is forced (whatever flush_interval_s says).
constexpr std::uint64_t kMaxBufferedRows = 16384;
constexpr std::size_t kMaxEvents = 256;      // events kept per file (the rest are counted)
constexpr std::size_t kMaxEventBytes = 512;  // longer event lines are cut

}  // namespace

void DisableHdf5CleanupAtExit() { H5dont_atexit(); }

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
  bool was_running = false;
  {
    std::lock_guard<std::mutex> lk(mu_);
    was_running = running_;
    stop_ = true;
  }
  if (was_running) {
    cv_.notify_all();
    thread_.join();
  }
  std::lock_guard<std::mutex> flk(file_mu_);
  {
    std::lock_guard<std::mutex> lk(mu_);
    running_ = false;
  }
  DrainLocked();
  if (file_) {
    TelemetryFileStatus st;
    CloseLocked(&st);
  }
}

void TelemetryWriter::Loop() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // per thread: failures are reported, not printed
  for (;;) {
    {
      std::lock_guard<std::mutex> flk(file_mu_);
      DrainLocked();
      if (file_ && !file_->f->failed() &&
          (std::chrono::steady_clock::now() - file_->last_flush >
               std::chrono::duration<double>(flush_interval_s_) ||
           file_->f->rows_buffered() >= kMaxBufferedRows)) {
        if (!file_->f->Flush(MetaLocked())) ReportFailureLocked();
        file_->last_flush = std::chrono::steady_clock::now();
        UpdateStatusLocked();
      }
    }
    // A short wait: the ring holds log_ring_capacity records (>= 16 cycles at the loop rate).
    std::unique_lock<std::mutex> lk(mu_);
    if (stop_) break;
    cv_.wait_for(lk, std::chrono::milliseconds(2));
    if (stop_) break;
  }
}

void TelemetryWriter::DrainLocked() {
  for (;;) {
    std::size_t n = 0;
    {
      std::lock_guard<std::mutex> lk(mu_);
      while (n < std::size(batch_) && ring_.pop(batch_[n])) ++n;
      for (std::size_t i = 0; i < n; ++i) CountLocked(batch_[i]);
      if (n > 0) {
        latest_ = batch_[n - 1];
        have_latest_ = true;
      }
      stats_.log_overflows = ring_.overflows();
    }
    if (n == 0) break;
    if (file_) {
      file_->appended += n;
      for (std::size_t i = 0; i < n; ++i) file_->f->Append(batch_[i]);
    }
  }
  UpdateStatusLocked();
}

void TelemetryWriter::CountLocked(const LogRecord& r) {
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
}

json TelemetryWriter::MetaLocked() const {
  json m = file_->meta;
  m["log_overflows"] = ring_.overflows() - file_->overflows_at_open;
  std::lock_guard<std::mutex> elk(events_mu_);
  m["events"] = events_;
  m["events_dropped"] = events_dropped_;
  if (file_->f->failed()) m["rows_dropped"] = file_->appended - file_->f->rows_written();
  return m;
}

void TelemetryWriter::ReportFailureLocked() {
  if (!file_ || file_->reported) return;
  file_->reported = true;
  const std::string msg = "telemetry: " + file_->f->error() + "; the log " + file_->f->path() +
                          " is incomplete: it holds the " +
                          std::to_string(file_->f->rows_written()) +
                          " rows up to the last flush, rows from now on are dropped";
  {
    std::lock_guard<std::mutex> lk(mu_);
    failed_ = true;
    if (error_.empty()) error_ = msg;
  }
  file_->error = msg;
  std::fprintf(errors_, "activeseatd: error: %s\n", msg.c_str());
  std::fflush(errors_);
  AddEvent(msg);
}

void TelemetryWriter::UpdateStatusLocked() {
  TelemetryFileStatus st;
  if (file_) {
    st.active = true;
    st.path = file_->f->path();
    const bool failed = file_->f->failed();
    st.records = failed ? file_->f->rows_written() : file_->appended;
    st.dropped = failed ? file_->appended - file_->f->rows_written() : 0;
    st.overflows = ring_.overflows() - file_->overflows_at_open;
    st.ok = !failed;
    st.error = file_->error.empty() && failed ? file_->f->error() : file_->error;
  } else {
    st = last_;
    st.active = false;
  }
  std::lock_guard<std::mutex> lk(mu_);
  status_ = st;
  status_overflow_base_ = file_ ? file_->overflows_at_open : 0;
}

void TelemetryWriter::Open(const std::string& path, LogFormat format,
                           const std::string& metadata_json) {
  std::lock_guard<std::mutex> flk(file_mu_);
  if (file_)
    throw ConfigError("path",
                      "= \"" + path + "\" (a log is already open: " + file_->f->path() + ")");
  json extra = json::object();
  if (!metadata_json.empty()) {
    extra = json::parse(metadata_json, nullptr, false);
    if (!extra.is_object()) throw ConfigError("metadata", "is not a JSON object");
  }
  DrainLocked();  // records before this call do not belong to the file
  auto f = std::make_unique<File>();
  f->overflows_at_open = ring_.overflows();
  json meta = extra;
  meta["schema"] = "plant";
  meta["format_version"] = 1;
  meta["sample_rate_hz"] = 1.0 / period_s_;
  json names = json::array(), units = json::object();
  for (const auto& c : TelemetryColumns()) {
    names.push_back(c.name);
    units[c.name] = c.unit;
  }
  meta["columns"] = names;
  meta["units"] = units;
  if (!meta.contains("start_utc")) meta["start_utc"] = UtcNowIso();
  meta["log_overflows"] = 0;
  meta["records"] = 0;
  meta["complete"] = false;
  meta["events"] = json::array();
  meta["events_dropped"] = 0;
  f->meta = meta;
  f->f = TelemetryFile::Create(path, format, meta, period_s_, options_);
  f->last_flush = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> elk(events_mu_);
    events_.clear();
    events_dropped_ = 0;
    events_open_ = true;
  }
  file_ = std::move(f);
  last_ = TelemetryFileStatus{};
  UpdateStatusLocked();
}

void TelemetryWriter::CloseLocked(TelemetryFileStatus* st) {
  File& f = *file_;
  const std::uint64_t overflows = ring_.overflows() - f.overflows_at_open;
  json meta = MetaLocked();
  meta["end_utc"] = UtcNowIso();
  if (!f.f->Close(meta)) ReportFailureLocked();
  {
    std::lock_guard<std::mutex> elk(events_mu_);
    events_.clear();
    events_open_ = false;
  }
  last_ = TelemetryFileStatus{};
  last_.path = f.f->failed() ? f.f->final_path() : f.f->final_path();
  last_.records = f.f->rows_written();
  last_.overflows = overflows;
  last_.ok = !f.f->failed();
  last_.error = f.error.empty() ? f.f->error() : f.error;
  if (f.f->failed() && f.error.empty()) last_.error = "telemetry: " + f.f->error();
  last_.dropped = f.appended - f.f->rows_written();
  file_.reset();
  UpdateStatusLocked();
  *st = last_;
}

TelemetryFileStatus TelemetryWriter::Close() {
  std::lock_guard<std::mutex> flk(file_mu_);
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

void TelemetryWriter::AddEvent(const std::string& text) {
  std::lock_guard<std::mutex> elk(events_mu_);
  if (!events_open_) return;
  if (events_.size() >= kMaxEvents) {
    ++events_dropped_;
    return;
  }
  std::string line = UtcNowIso() + " " + text;
  if (line.size() > kMaxEventBytes) line = line.substr(0, kMaxEventBytes) + "...";
  events_.push_back(std::move(line));
}

void TelemetryWriter::SetFileOptions(const TelemetryFileOptions& options) {
  std::lock_guard<std::mutex> flk(file_mu_);
  options_ = options;
}

TelemetryFileStatus TelemetryWriter::file_status() const {
  std::lock_guard<std::mutex> lk(mu_);
  TelemetryFileStatus st = status_;
  if (st.active) st.overflows = ring_.overflows() - status_overflow_base_;  // live, not drained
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
