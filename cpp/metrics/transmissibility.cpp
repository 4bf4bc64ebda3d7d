#include "metrics/transmissibility.hpp"

#include <cmath>
#include <string>
#include <unsupported/Eigen/FFT>

#include "common/config_error.hpp"
#include "metrics/vibration_metrics.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Samples [start, start + length) holding `periods` whole periods of f.
struct LockInWindow {
  std::size_t start = 0;
  std::size_t length = 0;
  int periods = 0;
};

LockInWindow ChooseWindow(std::size_t n_record, double fs_hz, double f_hz, double t0_s,
                          double t1_s) {
  RequirePositive("fs_hz", fs_hz);
  RequirePositive("f_hz", f_hz);
  if (f_hz >= 0.5 * fs_hz) {
    throw ConfigError("f_hz", "= " + FormatValue(f_hz) + " (must be below Nyquist fs/2 = " +
                                  FormatValue(0.5 * fs_hz) + ")");
  }
  RequireNonNegative("t0_s", t0_s);
  const double duration_s = static_cast<double>(n_record) / fs_hz;
  const double tol_s = 1e-9 / fs_hz;
  if (std::isinf(t1_s) && t1_s > 0) t1_s = duration_s;
  RequireFinite("t1_s", t1_s);
  if (t1_s > duration_s + tol_s) {
    throw ConfigError("t1_s", "= " + FormatValue(t1_s) + " (beyond the record end " +
                                  FormatValue(duration_s) + " s)");
  }
  if (!(t1_s > t0_s)) {
    throw ConfigError("t1_s",
                      "= " + FormatValue(t1_s) + " (must exceed t0_s = " + FormatValue(t0_s) + ")");
  }
  const double start_real = std::ceil(t0_s * fs_hz - 1e-9);
  const double usable_s = t1_s - start_real / fs_hz;
  // Samples available in [start, t1): indices start .. floor(t1 fs) (exclusive), capped by record.
  const double end_real = std::min(std::floor(t1_s * fs_hz + 1e-9), static_cast<double>(n_record));
  const double available = end_real - start_real;
  double periods = std::floor(usable_s * f_hz + 1e-9);
  double length = std::round(periods * fs_hz / f_hz);
  while (periods >= 1.0 && length > available) {
    periods -= 1.0;
    length = std::round(periods * fs_hz / f_hz);
  }
  if (periods < 1.0 || length < 2.0) {
    throw ConfigError("t1_s", "window [" + FormatValue(t0_s) + ", " + FormatValue(t1_s) +
                                  "] s holds less than one period of the " + FormatValue(f_hz) +
                                  " Hz analysis frequency");
  }
  LockInWindow w;
  w.start = static_cast<std::size_t>(start_real);
  w.length = static_cast<std::size_t>(length);
  w.periods = static_cast<int>(periods);
  return w;
}

std::complex<double> LockInOnWindow(const std::vector<double>& x, double fs_hz, double f_hz,
                                    const LockInWindow& w) {
  const double dphi = -2.0 * kPi * f_hz / fs_hz;
  std::complex<double> acc(0.0, 0.0);
  for (std::size_t i = 0; i < w.length; ++i) {
    const std::size_t n = w.start + i;
    // Phase from the absolute index keeps the time origin at the first record sample.
    acc += x[n] * std::polar(1.0, dphi * static_cast<double>(n));
  }
  return acc * (2.0 / static_cast<double>(w.length));
}

std::vector<double> MakeWindow(WelchWindow type, int length) {
  std::vector<double> w(static_cast<std::size_t>(length), 1.0);
  if (type == WelchWindow::kBoxcar) return w;
  const double a0 = type == WelchWindow::kHann ? 0.5 : 0.54;
  for (int n = 0; n < length; ++n) {
    w[static_cast<std::size_t>(n)] = a0 - (1.0 - a0) * std::cos(2.0 * kPi * n / length);
  }
  return w;
}

void DetrendSegment(Detrend type, std::vector<double>* seg) {
  const std::size_t n = seg->size();
  if (type == Detrend::kNone || n == 0) return;
  double mean = 0.0;
  for (double v : *seg) mean += v;
  mean /= static_cast<double>(n);
  if (type == Detrend::kConstant) {
    for (double& v : *seg) v -= mean;
    return;
  }
  // Least-squares line on centred abscissa u = i − (n−1)/2.
  const double c = 0.5 * static_cast<double>(n - 1);
  double suu = 0.0;
  double suv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) - c;
    suu += u * u;
    suv += u * ((*seg)[i] - mean);
  }
  const double slope = suu > 0.0 ? suv / suu : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    (*seg)[i] -= mean + slope * (static_cast<double>(i) - c);
  }
}

void RequireSameLength(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) {
    throw ConfigError("y", "has " + std::to_string(y.size()) + " samples but x has " +
                               std::to_string(x.size()) + " (must match)");
  }
}

}  // namespace

std::complex<double> LockInAmplitude(const std::vector<double>& x, double fs_hz, double f_hz,
                                     double t0_s, double t1_s) {
  RequireSignal("x", x, 2);
  const LockInWindow w = ChooseWindow(x.size(), fs_hz, f_hz, t0_s, t1_s);
  return LockInOnWindow(x, fs_hz, f_hz, w);
}

SteppedSineResult SteppedSineRatio(const std::vector<double>& x, const std::vector<double>& y,
                                   double fs_hz, double f_hz, double t0_s, double t1_s) {
  RequireSignal("x", x, 2);
  RequireSignal("y", y, 2);
  RequireSameLength(x, y);
  const LockInWindow w = ChooseWindow(x.size(), fs_hz, f_hz, t0_s, t1_s);
  SteppedSineResult r;
  r.frequency_hz = f_hz;
  r.input_amplitude = LockInOnWindow(x, fs_hz, f_hz, w);
  r.output_amplitude = LockInOnWindow(y, fs_hz, f_hz, w);
  if (std::abs(r.input_amplitude) == 0.0) {
    throw ConfigError("x",
                      "has zero amplitude at f_hz = " + FormatValue(f_hz) + " (ratio undefined)");
  }
  r.ratio = r.output_amplitude / r.input_amplitude;
  r.magnitude = std::abs(r.ratio);
  r.phase_rad = std::arg(r.ratio);
  r.periods = w.periods;
  r.window_start_s = static_cast<double>(w.start) / fs_hz;
  r.window_end_s = static_cast<double>(w.start + w.length) / fs_hz;
  return r;
}

H1Result H1Transmissibility(const std::vector<double>& x, const std::vector<double>& y,
                            double fs_hz, const WelchOptions& options) {
  RequireSignal("x", x, 2);
  RequireSignal("y", y, 2);
  RequireSameLength(x, y);
  RequirePositive("fs_hz", fs_hz);
  const int nperseg = options.nperseg;
  if (nperseg < 2 || static_cast<std::size_t>(nperseg) > x.size()) {
    throw ConfigError("nperseg", "= " + std::to_string(nperseg) + " (must be in [2, " +
                                     std::to_string(x.size()) + "], the record length)");
  }
  const int noverlap = options.noverlap == -1 ? nperseg / 2 : options.noverlap;
  if (noverlap < 0 || noverlap >= nperseg) {
    throw ConfigError("noverlap", "= " + std::to_string(options.noverlap) +
                                      " (must be in [0, nperseg) or -1 for nperseg/2)");
  }
  const std::size_t len = static_cast<std::size_t>(nperseg);
  const std::size_t step = static_cast<std::size_t>(nperseg - noverlap);
  const std::size_t num_segments = (x.size() - len) / step + 1;
  const std::size_t num_bins = len / 2 + 1;

  const std::vector<double> window = MakeWindow(options.window, nperseg);
  double sum_w2 = 0.0;
  for (double v : window) sum_w2 += v * v;

  H1Result r;
  r.nperseg = nperseg;
  r.noverlap = noverlap;
  r.num_segments = static_cast<int>(num_segments);
  r.frequency_hz.resize(num_bins);
  r.g_xx.assign(num_bins, 0.0);
  r.g_yy.assign(num_bins, 0.0);
  r.g_xy.assign(num_bins, std::complex<double>(0.0, 0.0));

  Eigen::FFT<double> fft;
  std::vector<double> sx(len);
  std::vector<double> sy(len);
  std::vector<std::complex<double>> fx;
  std::vector<std::complex<double>> fy;
  for (std::size_t k = 0; k < num_segments; ++k) {
    const std::size_t off = k * step;
    for (std::size_t i = 0; i < len; ++i) {
      sx[i] = x[off + i];
      sy[i] = y[off + i];
    }
    DetrendSegment(options.detrend, &sx);
    DetrendSegment(options.detrend, &sy);
    for (std::size_t i = 0; i < len; ++i) {
      sx[i] *= window[i];
      sy[i] *= window[i];
    }
    fft.fwd(fx, sx);
    fft.fwd(fy, sy);
    for (std::size_t b = 0; b < num_bins; ++b) {
      r.g_xx[b] += std::norm(fx[b]);
      r.g_yy[b] += std::norm(fy[b]);
      r.g_xy[b] += std::conj(fx[b]) * fy[b];
    }
  }

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double base = 1.0 / (fs_hz * sum_w2 * static_cast<double>(num_segments));
  r.h1.resize(num_bins);
  r.coherence.resize(num_bins);
  for (std::size_t b = 0; b < num_bins; ++b) {
    const bool single = b == 0 || (len % 2 == 0 && b == len / 2);
    const double c = single ? base : 2.0 * base;
    r.frequency_hz[b] = static_cast<double>(b) * fs_hz / static_cast<double>(len);
    r.g_xx[b] *= c;
    r.g_yy[b] *= c;
    r.g_xy[b] *= c;
    r.h1[b] = r.g_xx[b] > 0.0 ? r.g_xy[b] / r.g_xx[b] : std::complex<double>(nan, nan);
    const double den = r.g_xx[b] * r.g_yy[b];
    r.coherence[b] = den > 0.0 ? std::norm(r.g_xy[b]) / den : nan;
  }
  return r;
}

double ReductionRatio(double t_passive, double t_active) {
  RequirePositive("t_passive", t_passive);
  RequireNonNegative("t_active", t_active);
  return (t_passive - t_active) / t_passive * 100.0;
}

std::vector<double> ReductionRatio(const std::vector<double>& t_passive,
                                   const std::vector<double>& t_active) {
  if (t_passive.size() != t_active.size()) {
    throw ConfigError("t_active", "has " + std::to_string(t_active.size()) +
                                      " points but t_passive has " +
                                      std::to_string(t_passive.size()) + " (must match)");
  }
  RequireSignal("t_passive", t_passive);
  RequireSignal("t_active", t_active);
  std::vector<double> out(t_passive.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::string idx = "[" + std::to_string(i) + "] = ";
    if (!(t_passive[i] > 0.0)) {
      throw ConfigError("t_passive", idx + FormatValue(t_passive[i]) + " (must be > 0)");
    }
    if (t_active[i] < 0.0) {
      throw ConfigError("t_active", idx + FormatValue(t_active[i]) + " (must be >= 0)");
    }
    out[i] = (t_passive[i] - t_active[i]) / t_passive[i] * 100.0;
  }
  return out;
}

}  // namespace activeseat
