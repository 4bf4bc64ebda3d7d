#include "plant/spectral_synthesis.hpp"

#include <cmath>
#include <complex>
#include <unsupported/Eigen/FFT>

#include "common/config_error.hpp"
#include "plant/gaussian_rng.hpp"

namespace activeseat {
namespace {

constexpr double kTwoPi = 6.283185307179586;

bool IsFiveSmooth(std::size_t m) {
  for (std::size_t p : {2, 3, 5}) {
    while (m % p == 0) m /= p;
  }
  return m == 1;
}

}  // namespace

std::size_t RecordNodes(double duration_s, double sample_rate_hz) {
  RequirePositive("duration_s", duration_s);
  RequirePositive("sample_rate_hz", sample_rate_hz);
  const double intervals = std::round(duration_s * sample_rate_hz);
  if (intervals < 3.0 || intervals > 1e9) {
    throw ConfigError("duration_s", "= " + FormatValue(duration_s) + " gives " +
                                        FormatValue(intervals) + " intervals at " +
                                        FormatValue(sample_rate_hz) + " Hz (need 3 to 1e9)");
  }
  return static_cast<std::size_t>(intervals) + 1;
}

std::size_t FastFftSize(std::size_t n) {
  std::size_t m = n < 4 ? 4 : n;
  m += (4 - m % 4) % 4;
  while (!IsFiveSmooth(m / 4)) m += 4;
  return m;
}

double SplineSecondDerivativeGain(double f_hz, double sample_rate_hz) {
  const double c = std::cos(kTwoPi * f_hz / sample_rate_hz);
  return 6.0 * sample_rate_hz * sample_rate_hz * (c - 1.0) / (c + 2.0);
}

SynthesizedRecord SynthesizeGaussianRecord(const std::function<double(double)>& psd,
                                           SpectrumQuantity quantity, std::size_t num_samples,
                                           double sample_rate_hz, std::uint64_t seed) {
  using Complex = std::complex<double>;
  const std::size_t m = FastFftSize(num_samples);
  const double df = sample_rate_hz / static_cast<double>(m);
  std::vector<Complex> accel(m, Complex(0.0, 0.0));
  std::vector<Complex> disp(m, Complex(0.0, 0.0));
  GaussianRng rng(seed);
  // With the default (scaled) inverse, y_n = (1/M) Σ_j Y_j e^{+2πi jn/M}; Y_k = (M/2)(A_k − iB_k)
  // and Y_{M−k} = conj(Y_k) give y_n = Σ_k A_k cos(θ_k n) + B_k sin(θ_k n).
  const double half_m = 0.5 * static_cast<double>(m);
  for (std::size_t k = 1; k < m / 2; ++k) {
    const double a_k = rng.Next();
    const double b_k = rng.Next();
    const double f = static_cast<double>(k) * df;
    const double g = psd(f);
    if (!std::isfinite(g) || g < 0.0) {
      throw ConfigError(
          "psd", "G(" + FormatValue(f) + " Hz) = " + FormatValue(g) + " (must be finite and >= 0)");
    }
    const Complex c = std::sqrt(g * df) * half_m * Complex(a_k, -b_k);
    const double d = SplineSecondDerivativeGain(f, sample_rate_hz);
    const Complex ca = quantity == SpectrumQuantity::kAcceleration ? c : c * d;
    const Complex cx = quantity == SpectrumQuantity::kAcceleration ? c / d : c;
    accel[k] = ca;
    accel[m - k] = std::conj(ca);
    disp[k] = cx;
    disp[m - k] = std::conj(cx);
  }
  Eigen::FFT<double> fft;
  SynthesizedRecord out;
  fft.inv(out.acceleration_m_per_s2, accel);
  fft.inv(out.displacement_m, disp);
  out.acceleration_m_per_s2.resize(num_samples);
  out.displacement_m.resize(num_samples);
  return out;
}

std::vector<double> ZeroPhaseFilter(const std::vector<double>& signal, double sample_rate_hz,
                                    const std::function<double(double)>& gain) {
  const std::size_t n = signal.size();
  const std::size_t m = FastFftSize(2 * n);
  std::vector<double> padded(signal);
  padded.resize(m, 0.0);
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, padded);
  const double df = sample_rate_hz / static_cast<double>(m);
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t k = j <= m / 2 ? j : m - j;
    spectrum[j] *= gain(static_cast<double>(k) * df);
  }
  std::vector<double> out;
  fft.inv(out, spectrum);
  out.resize(n);
  return out;
}

double ButterworthLowpassGain(double f_hz, double cutoff_hz, int order) {
  return 1.0 / std::sqrt(1.0 + std::pow(std::abs(f_hz) / cutoff_hz, 2.0 * order));
}

double ButterworthHighpassGain(double f_hz, double cutoff_hz, int order) {
  if (f_hz == 0.0) return 0.0;
  return 1.0 / std::sqrt(1.0 + std::pow(cutoff_hz / std::abs(f_hz), 2.0 * order));
}

}  // namespace activeseat
