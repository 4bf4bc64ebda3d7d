#include "device/replay_backend.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "common/config_error.hpp"
#include "device/backend_table_reader.hpp"
#include "device/daq_channel_map.hpp"
#include "device/log_reader.hpp"

namespace activeseat {

std::array<std::string, kNumSensorChannels> ReplayBackendConfig::DefaultColumns() {
  std::array<std::string, kNumSensorChannels> c;
  for (int i = 0; i < kNumSensorChannels; ++i) c[i] = SensorChannelName(i);
  return c;
}

void Validate(const ReplayBackendConfig& c) {
  if (c.file.empty()) throw ConfigError("file", "is empty (must name a .csv, .h5 or .hdf5 log)");
  RequireNonNegative("start_offset_s", c.start_offset_s);
  if (!std::isnan(c.sample_time_s)) RequirePositive("sample_time_s", c.sample_time_s);
  Prefixed("calibration.", [&] { Validate(c.calibration); });
}

ReplayBackendConfig ParseReplayBackendConfig(const toml::table& table, std::string_view prefix) {
  ReplayBackendConfig c;
  BackendTableReader r(table, prefix);
  r.CheckKnown({"file", "loop", "start_offset_s", "sample_time_s", "sequence_column", "columns"});
  r.String("file", &c.file);
  r.Bool("loop", &c.loop);
  r.Number("start_offset_s", &c.start_offset_s);
  r.Number("sample_time_s", &c.sample_time_s);
  r.String("sequence_column", &c.sequence_column);
  if (const toml::table* t = r.Table("columns")) {
    BackendTableReader rc(*t, r.Name("columns"));
    rc.CheckKnown(
        {SensorChannelName(0), SensorChannelName(1), SensorChannelName(2), SensorChannelName(3)});
    for (int i = 0; i < kNumSensorChannels; ++i) rc.String(SensorChannelName(i), &c.columns[i]);
  }
  if (!r.Has("file")) throw ConfigError(r.Name("file"), "is missing (the log to replay)");
  try {
    Validate(c);
  } catch (const ConfigError& e) {
    throw ConfigError(r.Name(e.field().c_str()), e.message());
  }
  return c;
}

ReplayBackend::ReplayBackend(const ReplayBackendConfig& config)
    : cfg_(config), cal_(config.calibration) {
  Validate(cfg_);
}

void ReplayBackend::Load() {
  const LogData log = ReadLog(cfg_.file);
  const std::string& path = log.path;
  const std::vector<double>& t = log.column("time");
  const std::size_t rows = t.size();
  if (rows < 2)
    throw ConfigError(path, "column 'time' has " + std::to_string(rows) +
                                " value(s) (a replay needs at least 2 samples)");
  for (std::size_t i = 0; i < rows; ++i)
    if (!std::isfinite(t[i]))
      throw ConfigError(path, "column 'time' row " + std::to_string(i) + " is not finite");
  // Every step against the median step (so a gap is reported where it is), then the mean period.
  std::vector<double> steps(rows - 1);
  for (std::size_t i = 1; i < rows; ++i) steps[i - 1] = t[i] - t[i - 1];
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (std::size_t i = 1; i < rows; ++i) {
    const double dt = steps[i - 1];
    if (!(dt > 0.0) || !(std::fabs(dt - median) <= 1e-3 * median))
      throw ConfigError(path, "column 'time' is not uniformly sampled: step " + FormatValue(dt) +
                                  " s at row " + std::to_string(i) + " (median step " +
                                  FormatValue(median) + " s)");
  }
  const double T = (t[rows - 1] - t[0]) / static_cast<double>(rows - 1);
  if (!std::isnan(cfg_.sample_time_s) &&
      std::fabs(T - cfg_.sample_time_s) > 1e-4 * cfg_.sample_time_s)
    throw ConfigError(path, "column 'time' has the period " + FormatValue(T) +
                                " s, not the configured sample_time_s = " +
                                FormatValue(cfg_.sample_time_s) + " s");
  std::size_t start = 0;
  while (start < rows && t[start] - t[0] < cfg_.start_offset_s - 1e-6 * T) ++start;
  if (start >= rows)
    throw ConfigError(path, "start_offset_s = " + FormatValue(cfg_.start_offset_s) +
                                " lies beyond the end of column 'time' (" +
                                FormatValue(t[rows - 1] - t[0]) + " s)");
  const std::size_t n = rows - start;

  // Sequence numbers: from the log, or counted.
  std::vector<std::uint32_t> seq(n);
  std::vector<bool> fresh(n, true);
  const int seq_col = cfg_.sequence_column.empty() ? -1 : log.find(cfg_.sequence_column);
  if (seq_col >= 0) {
    const std::vector<double>& s = log.values[static_cast<std::size_t>(seq_col)];
    for (std::size_t i = 0; i < n; ++i) {
      const double v = s[start + i];
      if (!(v >= 0.0 && v < 4294967296.0 && v == std::floor(v)))
        throw ConfigError(path, "column '" + cfg_.sequence_column + "' row " +
                                    std::to_string(start + i) + " = " + FormatValue(v) +
                                    " (must be an integer in [0, 2^32))");
      seq[i] = static_cast<std::uint32_t>(v);
      if (i > 0 && seq[i] < seq[i - 1])
        throw ConfigError(path, "column '" + cfg_.sequence_column + "' decreases at row " +
                                    std::to_string(start + i));
      // A repeated number: the logged loop got no new sample in that cycle; so does the replay.
      fresh[i] = i == 0 || seq[i] > seq[i - 1];
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) seq[i] = static_cast<std::uint32_t>(i);
  }

  // Sensor channels → counts.
  std::vector<std::array<std::int32_t, kNumSensorChannels>> counts(n);
  const std::vector<double>* platform = nullptr;
  for (int c = 0; c < kNumSensorChannels; ++c) {
    const std::string& name = cfg_.columns[c];
    const std::int32_t invalid = InvalidReadingCounts(cal_, c);
    if (name.empty()) {
      for (auto& row : counts) row[c] = invalid;
      continue;
    }
    const std::vector<double>* col = nullptr;
    std::vector<double> derived;
    if (log.find(name) >= 0) {
      col = &log.column(name);
    } else if (c == kChannelSeatDisplacement && log.find("deformation") >= 0 && platform) {
      const std::vector<double>& x = log.column("deformation");
      derived.resize(rows);
      for (std::size_t i = 0; i < rows; ++i) derived[i] = (*platform)[i] + x[i];
      col = &derived;
    } else {
      log.column(name);  // throws: missing column, naming the file and the columns it has
    }
    if (c == kChannelPlatformDisplacement) platform = col;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = (*col)[start + i];
      counts[i][c] = std::isnan(v) ? invalid : cal_.ToCounts(c, v);
    }
  }

  std::vector<std::int64_t> t_ns(n);
  for (std::size_t i = 0; i < n; ++i) t_ns[i] = std::llround((t[start + i] - t[start]) * 1e9);
  counts_ = std::move(counts);
  seq_ = std::move(seq);
  fresh_.assign(fresh.begin(), fresh.end());
  t_ns_ = std::move(t_ns);
  metadata_ = log.metadata_json;
  period_s_ = T;
  n_ = n;
  lap_ns_ = t_ns_.back() + std::llround(T * 1e9);
  lap_seq_ = seq_.back() - seq_.front() + 1;
  loaded_ = true;
}

BackendResult ReplayBackend::OnConfigure() {
  try {
    if (!loaded_) Load();
  } catch (const std::exception& e) {
    return {BackendStatus::kError, e.what()};
  }
  next_ = 0;
  laps_ = 0;
  rows_ = 0;
  delivered_ = 0;
  finished_ = false;
  enabled_ = false;
  return {BackendStatus::kOk, "replay: " + cfg_.file + ", " + std::to_string(n_) + " samples at " +
                                  FormatValue(period_s_) + " s" + (cfg_.loop ? ", looped" : "")};
}

BackendResult ReplayBackend::OnActivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult ReplayBackend::OnDeactivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult ReplayBackend::OnShutdown() { return {BackendStatus::kOk, "ok"}; }

ReadStatus ReplayBackend::read(SensorSample& sample, std::int64_t) noexcept {
  if (!configured() || n_ == 0) return ReadStatus::kNotReady;
  if (finished_) return ReadStatus::kNoNewSample;
  const std::size_t i = next_;
  const std::uint64_t lap = laps_;
  ++rows_;
  if (++next_ == n_) {
    if (cfg_.loop) {
      next_ = 0;
      ++laps_;
    } else {
      finished_ = true;
    }
  }
  if (!fresh_[i]) return ReadStatus::kNoNewSample;  // the logged cycle had no new sample
  sample.seq = seq_[i] + static_cast<std::uint32_t>(lap * lap_seq_);
  sample.t_device_ns = t_ns_[i] + static_cast<std::int64_t>(lap) * lap_ns_;
  sample.status = enabled_ ? kStatusDriveEnabled : 0u;
  sample.last_command_seq = static_cast<std::uint32_t>(writes_);
  sample.raw_counts = counts_[i];
  ++delivered_;
  return ReadStatus::kOk;
}

WriteStatus ReplayBackend::write(const Command& command) noexcept {
  if (!active()) return WriteStatus::kNotActive;
  enabled_ = command.drive_enable;
  last_ = command;
  ++writes_;
  return WriteStatus::kOk;
}

WriteStatus ReplayBackend::write_safe() noexcept {
  if (!configured()) return WriteStatus::kNotReady;
  enabled_ = false;
  ++safe_writes_;
  return WriteStatus::kOk;
}

}  // namespace activeseat
