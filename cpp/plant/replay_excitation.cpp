#include "plant/replay_excitation.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "common/config_error.hpp"
#include "common/dsp.hpp"
#include "common/io_error.hpp"
#include "plant/natural_spline.hpp"
#include "plant/spectral_synthesis.hpp"

namespace activeseat {
namespace {

constexpr int kFilterOrder = 4;

void ValidateRecord(const std::vector<double>& time_s, const std::vector<double>& values) {
  if (values.size() != time_s.size()) {
    throw ConfigError("values", "has " + std::to_string(values.size()) +
                                    " samples but time_s has " + std::to_string(time_s.size()));
  }
  RequireSignal("time_s", time_s, 4);
  RequireSignal("values", values);
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (!(time_s[i] > time_s[i - 1])) {
      throw ConfigError("time_s[" + std::to_string(i) + "]",
                        "= " + FormatValue(time_s[i]) + " is not greater than time_s[" +
                            std::to_string(i - 1) + "] = " + FormatValue(time_s[i - 1]) +
                            " (time must be strictly increasing)");
    }
  }
}

double MedianInterval(const std::vector<double>& time_s) {
  std::vector<double> dt(time_s.size() - 1);
  for (std::size_t i = 0; i + 1 < time_s.size(); ++i) dt[i] = time_s[i + 1] - time_s[i];
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

// Values at t_0 + k·dt, k < n, by linear or natural-cubic-spline interpolation of (t_i, y_i).
std::vector<double> Resample(const std::vector<double>& t, const std::vector<double>& y, double dt,
                             std::size_t n, bool cubic) {
  // Linear interpolation is the spline formula with zero second derivatives.
  const std::vector<double> m =
      cubic ? NaturalSplineSecondDerivatives(t, y) : std::vector<double>(t.size(), 0.0);
  std::vector<double> out(n);
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = std::min(t.front() + dt * static_cast<double>(k), t.back());
    while (i + 2 < t.size() && t[i + 1] <= tk) ++i;
    out[k] = CubicSplineValue(t, y, m, i, tk);
  }
  return out;
}

// Zero-phase filtering of x with odd-reflection extension (as scipy's filtfilt): the record is
// extended by its point reflections about both end points, the straight line between the ends of
// the extension is removed (so the zero-padded FFT sees no jump), and the line is restored unless
// there is a high-pass.
void FilterDisplacement(std::vector<double>* y, double fs, double highpass_hz, double lowpass_hz) {
  if (highpass_hz <= 0.0 && lowpass_hz <= 0.0) return;
  const std::vector<double>& x = *y;
  const std::size_t n = x.size();
  std::vector<double> ext;
  ext.reserve(3 * n - 2);
  for (std::size_t j = n - 1; j >= 1; --j) ext.push_back(2.0 * x.front() - x[j]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t j = n - 1; j-- > 0;) ext.push_back(2.0 * x.back() - x[j]);
  const double first = ext.front();
  const double step = (ext.back() - first) / static_cast<double>(ext.size() - 1);
  for (std::size_t k = 0; k < ext.size(); ++k) ext[k] -= first + step * static_cast<double>(k);
  ext = ZeroPhaseFilter(ext, fs, [highpass_hz, lowpass_hz](double f) {
    double g = 1.0;
    if (highpass_hz > 0.0) g *= ButterworthHighpassGain(f, highpass_hz, kFilterOrder);
    if (lowpass_hz > 0.0) g *= ButterworthLowpassGain(f, lowpass_hz, kFilterOrder);
    return g;
  });
  const double restore = highpass_hz > 0.0 ? 0.0 : 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = k + n - 1;
    (*y)[k] = ext[i] + restore * (first + step * static_cast<double>(i));
  }
}

SampledExcitation Build(const std::vector<double>& time_s, const std::vector<double>& values,
                        const ReplayParams& p, const std::string& source) {
  const bool is_displacement = p.quantity == ReplayQuantity::kDisplacement;
  if (!is_displacement && p.quantity != ReplayQuantity::kAcceleration) {
    throw ConfigError("quantity", "= " + std::to_string(static_cast<int>(p.quantity)) +
                                      " (must be acceleration or displacement)");
  }
  ValidateRecord(time_s, values);
  RequireNonNegative("sample_rate_hz", p.sample_rate_hz);
  const double dt = p.sample_rate_hz > 0.0 ? 1.0 / p.sample_rate_hz : MedianInterval(time_s);
  const double fs = 1.0 / dt;
  const double span = time_s.back() - time_s.front();
  const std::size_t n = static_cast<std::size_t>(std::floor(span / dt + 1e-9)) + 1;
  if (n < 4) {
    throw ConfigError("sample_rate_hz", "= " + FormatValue(fs) + " gives " + std::to_string(n) +
                                            " samples over " + FormatValue(span) +
                                            " s (need at least 4)");
  }
  RequireNonNegative("highpass_hz", p.highpass_hz);
  RequireNonNegative("lowpass_hz", p.lowpass_hz);
  if (p.highpass_hz >= 0.5 * fs) {
    throw ConfigError("highpass_hz", "= " + FormatValue(p.highpass_hz) +
                                         " (must be below fs/2 = " + FormatValue(0.5 * fs) + ")");
  }
  if (p.lowpass_hz >= 0.5 * fs) {
    throw ConfigError("lowpass_hz", "= " + FormatValue(p.lowpass_hz) +
                                        " (must be below fs/2 = " + FormatValue(0.5 * fs) + ")");
  }
  std::vector<double> y = Resample(time_s, values, dt, n, is_displacement);
  char name[64];
  std::snprintf(name, sizeof(name), " (%zu samples at %g Hz)", n, fs);
  const std::string label = std::string("replay ") +
                            (is_displacement ? "displacement " : "acceleration ") + source + name;
  const bool filtering = p.highpass_hz > 0.0 || p.lowpass_hz > 0.0;
  if (!is_displacement) {
    SampledExcitation integrated =
        SampledExcitation::FromAcceleration(std::move(y), dt, filtering ? 0.0 : p.taper_s, label);
    if (!filtering) return integrated;
    y = integrated.displacement_samples();
  }
  FilterDisplacement(&y, fs, p.highpass_hz, p.lowpass_hz);
  return SampledExcitation::FromDisplacement(std::move(y), dt, p.taper_s, label);
}

std::string Trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n\"'");
  if (b == std::string::npos) return "";
  const std::size_t e = s.find_last_not_of(" \t\r\n\"'");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitCells(const std::string& line, char delimiter) {
  std::vector<std::string> cells;
  if (delimiter == ' ') {
    std::istringstream in(line);
    std::string cell;
    while (in >> cell) cells.push_back(Trim(cell));
    return cells;
  }
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, begin);
    cells.push_back(Trim(line.substr(begin, end == std::string::npos ? end : end - begin)));
    if (end == std::string::npos) return cells;
    begin = end + 1;
  }
}

std::size_t FindColumn(const std::vector<std::string>& header, const std::string& field,
                       const std::string& column, const std::string& path) {
  const auto it = std::find(header.begin(), header.end(), column);
  if (it != header.end()) return static_cast<std::size_t>(it - header.begin());
  std::string names;
  for (const std::string& h : header) names += (names.empty() ? "" : ", ") + h;
  throw ConfigError(field,
                    "'" + column + "' is not a column of " + path + " (columns: " + names + ")");
}

double ParseCell(const std::vector<std::string>& cells, std::size_t column,
                 const std::string& field, const std::string& path, int line_number) {
  const std::string where = path + " line " + std::to_string(line_number);
  if (column >= cells.size()) throw ConfigError(field, where + " has no cell in that column");
  const std::string& cell = cells[column];
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (cell.empty() || end != cell.c_str() + cell.size()) {
    throw ConfigError(field, where + ": '" + cell + "' is not a number");
  }
  return value;
}

}  // namespace

ReplayExcitation::ReplayExcitation(const std::vector<double>& time_s,
                                   const std::vector<double>& values, const ReplayParams& params,
                                   const std::string& source)
    : SampledExcitation(Build(time_s, values, params, source)), params_(params) {}

ReplayExcitation ReplayExcitation::FromCsv(const std::string& path, const std::string& time_column,
                                           const std::string& value_column,
                                           const ReplayParams& params) {
  std::ifstream in(path);
  if (!in) {
    const int err = errno;
    throw IoError("path", "cannot open '" + path + "' (" + std::strerror(err) + ")", path, err);
  }
  std::string line;
  int line_number = 0;
  char delimiter = ',';
  std::vector<std::string> header;
  std::size_t time_index = 0;
  std::size_t value_index = 0;
  std::vector<double> time_s;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    if (header.empty()) {
      delimiter = line.find(',') != std::string::npos   ? ','
                  : line.find(';') != std::string::npos ? ';'
                                                        : ' ';
      header = SplitCells(line, delimiter);
      time_index = FindColumn(header, "time_column", time_column, path);
      value_index = FindColumn(header, "value_column", value_column, path);
      continue;
    }
    const std::vector<std::string> cells = SplitCells(line, delimiter);
    time_s.push_back(ParseCell(cells, time_index, "time_column", path, line_number));
    values.push_back(ParseCell(cells, value_index, "value_column", path, line_number));
  }
  if (header.empty()) throw ConfigError("path", "'" + path + "' has no header line");
  return ReplayExcitation(time_s, values, params, path);
}

}  // namespace activeseat
