#include "metrics/vibration_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

/// a_w r.m.s. that must be non-zero because it divides a ratio.
double NonZeroRms(const std::vector<double>& a_w) {
  const double r = Rms(a_w);
  if (r == 0.0) throw ConfigError("a_w", "is identically zero (ratio undefined)");
  return r;
}

}  // namespace

double WeightedRms(const std::vector<double>& a, double fs_hz, Weighting weighting,
                   Discretization method) {
  RequireSignal("a", a);
  return Rms(ApplyWeighting(a, fs_hz, weighting, method));
}

std::vector<double> RunningRms(const std::vector<double>& a_w, double fs_hz, double tau_s,
                               RunningRmsMethod method) {
  RequireSignal("a_w", a_w);
  RequirePositive("fs_hz", fs_hz);
  RequirePositive("tau_s", tau_s);
  std::vector<double> out(a_w.size());
  if (method == RunningRmsMethod::kExponential) {
    const double alpha = -std::expm1(-1.0 / (tau_s * fs_hz));
    double y = 0.0;
    for (std::size_t n = 0; n < a_w.size(); ++n) {
      y = (1.0 - alpha) * y + alpha * a_w[n] * a_w[n];
      out[n] = std::sqrt(y);
    }
    return out;
  }
  const double m_real = std::max(1.0, std::round(tau_s * fs_hz));
  if (m_real > 1e15) throw ConfigError("tau_s", "= " + FormatValue(tau_s) + " (too long)");
  const std::size_t m = static_cast<std::size_t>(m_real);
  // Windowed sum of squares; recomputed exactly every m samples to bound round-off drift.
  double sum = 0.0;
  for (std::size_t n = 0; n < a_w.size(); ++n) {
    if (n % m == 0 && n > 0) {
      sum = 0.0;
      for (std::size_t k = n - m + 1; k < n; ++k) sum += a_w[k] * a_w[k];
    } else if (n >= m) {
      sum -= a_w[n - m] * a_w[n - m];
    }
    sum += a_w[n] * a_w[n];
    out[n] = std::sqrt(std::max(sum, 0.0) / m_real);
  }
  return out;
}

double Mtvv(const std::vector<double>& a_w, double fs_hz, double tau_s, RunningRmsMethod method) {
  const std::vector<double> r = RunningRms(a_w, fs_hz, tau_s, method);
  return *std::max_element(r.begin(), r.end());
}

double Vdv(const std::vector<double>& a_w, double fs_hz) {
  RequireSignal("a_w", a_w);
  RequirePositive("fs_hz", fs_hz);
  double s = 0.0;
  for (double v : a_w) s += (v * v) * (v * v);
  return std::pow(s / fs_hz, 0.25);
}

double CrestFactor(const std::vector<double>& a_w) {
  RequireSignal("a_w", a_w);
  const double r = NonZeroRms(a_w);
  return Peak(a_w) / r;
}

double MtvvRatio(const std::vector<double>& a_w, double fs_hz, double tau_s,
                 RunningRmsMethod method) {
  RequireSignal("a_w", a_w);
  const double r = NonZeroRms(a_w);
  return Mtvv(a_w, fs_hz, tau_s, method) / r;
}

double VdvRatio(const std::vector<double>& a_w, double fs_hz) {
  RequireSignal("a_w", a_w);
  RequirePositive("fs_hz", fs_hz);
  const double r = NonZeroRms(a_w);
  const double duration_s = static_cast<double>(a_w.size()) / fs_hz;
  return Vdv(a_w, fs_hz) / (r * std::pow(duration_s, 0.25));
}

double DailyExposureA8(double a, double exposure_duration_s) {
  RequireNonNegative("a", a);
  RequireNonNegative("exposure_duration_s", exposure_duration_s);
  return a * std::sqrt(exposure_duration_s / kA8ReferenceDurationS);
}

double Seat(const std::vector<double>& a_platform, const std::vector<double>& a_seat, double fs_hz,
            Weighting weighting, Discretization method) {
  RequireSignal("a_platform", a_platform);
  RequireSignal("a_seat", a_seat);
  if (a_platform.size() != a_seat.size()) {
    throw ConfigError("a_seat", "has " + std::to_string(a_seat.size()) +
                                    " samples but a_platform has " +
                                    std::to_string(a_platform.size()) + " (must match)");
  }
  const double a_wp = Rms(ApplyWeighting(a_platform, fs_hz, weighting, method));
  if (a_wp == 0.0) throw ConfigError("a_platform", "has zero weighted r.m.s. (SEAT undefined)");
  return Rms(ApplyWeighting(a_seat, fs_hz, weighting, method)) / a_wp;
}

double SeatFromTransmissibility(const std::vector<double>& f_hz,
                                const std::vector<double>& transmissibility,
                                const std::vector<double>& floor_psd, Weighting weighting) {
  RequireSignal("f_hz", f_hz, 2);
  RequireSignal("transmissibility", transmissibility);
  RequireSignal("floor_psd", floor_psd);
  const std::size_t n = f_hz.size();
  if (transmissibility.size() != n) {
    throw ConfigError("transmissibility", "has " + std::to_string(transmissibility.size()) +
                                              " points but f_hz has " + std::to_string(n));
  }
  if (floor_psd.size() != n) {
    throw ConfigError("floor_psd", "has " + std::to_string(floor_psd.size()) +
                                       " points but f_hz has " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string idx = "[" + std::to_string(i) + "] = ";
    if (f_hz[i] < 0.0) throw ConfigError("f_hz", idx + FormatValue(f_hz[i]) + " (must be >= 0)");
    if (i > 0 && !(f_hz[i] > f_hz[i - 1])) {
      throw ConfigError("f_hz", idx + FormatValue(f_hz[i]) + " (must be strictly increasing)");
    }
    if (transmissibility[i] < 0.0) {
      throw ConfigError("transmissibility",
                        idx + FormatValue(transmissibility[i]) + " (must be >= 0)");
    }
    if (floor_psd[i] < 0.0) {
      throw ConfigError("floor_psd", idx + FormatValue(floor_psd[i]) + " (must be >= 0)");
    }
  }
  double num = 0.0;
  double den = 0.0;
  double prev_num = 0.0;
  double prev_den = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w2 = std::norm(WeightingResponse(weighting, f_hz[i]));
    const double d = floor_psd[i] * w2;
    const double u = transmissibility[i] * transmissibility[i] * d;
    if (i > 0) {
      const double df = f_hz[i] - f_hz[i - 1];
      num += 0.5 * df * (u + prev_num);
      den += 0.5 * df * (d + prev_den);
    }
    prev_num = u;
    prev_den = d;
  }
  if (!(den > 0.0)) {
    throw ConfigError("floor_psd", "has zero weighted power on the grid (SEAT undefined)");
  }
  return std::sqrt(num / den);
}

}  // namespace activeseat
