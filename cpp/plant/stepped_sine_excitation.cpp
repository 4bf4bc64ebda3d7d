#include "plant/stepped_sine_excitation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// max(periods, ⌈min_s·f⌉), tolerant of rounding in min_s·f.
int WholePeriods(int periods, double min_s, double frequency_hz) {
  const double needed = std::ceil(min_s * frequency_hz - 1e-9);
  return std::max(periods, static_cast<int>(needed));
}

}  // namespace

std::vector<double> LogSpacedFrequencies(double low_hz, double high_hz, int count) {
  RequirePositive("low_hz", low_hz);
  RequirePositive("high_hz", high_hz);
  if (high_hz < low_hz) {
    throw ConfigError("high_hz", "= " + FormatValue(high_hz) +
                                     " (must be >= low_hz = " + FormatValue(low_hz) + ")");
  }
  if (count < 1) throw ConfigError("count", "= " + std::to_string(count) + " (must be >= 1)");
  std::vector<double> out(static_cast<std::size_t>(count), low_hz);
  const double log_ratio = std::log(high_hz / low_hz);
  for (int i = 1; i < count; ++i) {
    out[static_cast<std::size_t>(i)] = low_hz * std::exp(log_ratio * i / (count - 1));
  }
  if (count > 1) out.back() = high_hz;
  return out;
}

SteppedSineExcitation::SteppedSineExcitation(const SteppedSineParams& params) : params_(params) {
  if (params.frequencies_hz.empty()) throw ConfigError("frequencies_hz", "is empty");
  for (std::size_t i = 0; i < params.frequencies_hz.size(); ++i) {
    RequirePositive("frequencies_hz[" + std::to_string(i) + "]", params.frequencies_hz[i]);
  }
  RequirePositive("acceleration_amplitude_m_per_s2", params.acceleration_amplitude_m_per_s2);
  RequireNonNegative("max_displacement_m", params.max_displacement_m);
  if (params.settle_periods < 1) {
    throw ConfigError("settle_periods",
                      "= " + std::to_string(params.settle_periods) + " (must be >= 1)");
  }
  if (params.measure_periods < 1) {
    throw ConfigError("measure_periods",
                      "= " + std::to_string(params.measure_periods) + " (must be >= 1)");
  }
  if (params.fade_periods < 0 || params.fade_periods > params.settle_periods) {
    throw ConfigError("fade_periods", "= " + std::to_string(params.fade_periods) +
                                          " (must be in [0, settle_periods = " +
                                          std::to_string(params.settle_periods) + "])");
  }
  RequireNonNegative("min_settle_s", params.min_settle_s);
  RequireNonNegative("min_measure_s", params.min_measure_s);

  double start_s = 0.0;
  for (double f : params.frequencies_hz) {
    const double omega = kTwoPi * f;
    double x_amp = params.acceleration_amplitude_m_per_s2 / (omega * omega);
    if (params.max_displacement_m > 0.0) x_amp = std::min(x_amp, params.max_displacement_m);
    const int n_settle = WholePeriods(params.settle_periods, params.min_settle_s, f);
    const int n_measure = WholePeriods(params.measure_periods, params.min_measure_s, f);
    const double period_s = 1.0 / f;
    const double fade_s = params.fade_periods * period_s;
    const double length_s = (n_settle + n_measure + params.fade_periods) * period_s;
    dwells_.push_back({f, x_amp * omega * omega, start_s, n_settle * period_s,
                       start_s + (n_settle + n_measure) * period_s});
    displacement_amp_m_.push_back(x_amp);
    envelopes_.emplace_back(fade_s, fade_s, length_s);
    start_s += length_s;
    dwell_end_s_.push_back(start_s);
  }
}

PlatformMotion SteppedSineExcitation::Evaluate(double t_s) const noexcept {
  if (!(t_s >= 0.0) || t_s >= dwell_end_s_.back()) return {};
  const std::size_t i = static_cast<std::size_t>(
      std::upper_bound(dwell_end_s_.begin(), dwell_end_s_.end(), t_s) - dwell_end_s_.begin());
  const SineDwell& d = dwells_[i];
  const double tau = t_s - d.start_s;
  return FadedSine(displacement_amp_m_[i], kTwoPi * d.frequency_hz, tau, envelopes_[i].At(tau));
}

std::string SteppedSineExcitation::name() const {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "stepped sine %zu dwells %g-%g Hz, %g m/s²",
                params_.frequencies_hz.size(),
                *std::min_element(params_.frequencies_hz.begin(), params_.frequencies_hz.end()),
                *std::max_element(params_.frequencies_hz.begin(), params_.frequencies_hz.end()),
                params_.acceleration_amplitude_m_per_s2);
  std::string out = buf;
  if (params_.max_displacement_m > 0.0) {
    std::snprintf(buf, sizeof(buf), " (<= %g mm)", 1e3 * params_.max_displacement_m);
    out += buf;
  }
  return out;
}

}  // namespace activeseat
