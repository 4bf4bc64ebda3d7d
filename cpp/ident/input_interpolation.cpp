#include "ident/input_interpolation.hpp"

#include <complex>
#include <string>
#include <unsupported/Eigen/FFT>

#include "common/config_error.hpp"

namespace activeseat {

namespace {

using Complex = std::complex<double>;

int LargestPrimeFactor(int n) {
  int largest = 1;
  for (int p = 2; static_cast<long long>(p) * p <= n; ++p)
    while (n % p == 0) {
      largest = p;
      n /= p;
    }
  return n > 1 ? n : largest;
}

// The trigonometric interpolant of the period y (length L) at t = m/P, m = 0..L·P − 1: the
// spectrum zero-padded to L·P bins (the Nyquist bin of an even L split between ±L/2).
std::vector<double> UpsamplePeriodic(const std::vector<double>& y, int p) {
  const int len = static_cast<int>(y.size());
  Eigen::FFT<double> fft;
  std::vector<Complex> in(y.begin(), y.end()), spec;
  fft.fwd(spec, in);
  const int big = len * p;
  std::vector<Complex> padded(big, Complex(0.0, 0.0));
  const int half = len / 2;
  for (int i = 0; i < len; ++i) {
    if (len % 2 == 0 && i == half) {
      padded[half] += 0.5 * spec[i];
      padded[big - half] += 0.5 * spec[i];
    } else if (i < half || (len % 2 == 1 && i == half)) {
      padded[i] = spec[i];
    } else {
      padded[big - (len - i)] = spec[i];
    }
  }
  std::vector<Complex> out;
  fft.inv(out, padded);  // scaled by 1/big
  std::vector<double> r(big);
  for (int i = 0; i < big; ++i) r[i] = out[i].real() * p;
  return r;
}

int NextPowerOfTwo(int n) {
  int m = 1;
  while (m < n) m *= 2;
  return m;
}

}  // namespace

const char* InputInterpolationName(InputInterpolation kind) {
  switch (kind) {
    case InputInterpolation::kZoh:
      return "zoh";
    case InputInterpolation::kLinear:
      return "linear";
    case InputInterpolation::kCubic:
      return "cubic";
    case InputInterpolation::kBandlimited:
      return "bandlimited";
    case InputInterpolation::kBandlimitedPeriodic:
      return "bandlimited_periodic";
  }
  return "unknown";
}

std::vector<double> InterpolateInput(const std::vector<double>& u, InputInterpolation kind, int p,
                                     bool periodic, const std::string& field) {
  const int n = static_cast<int>(u.size());
  if (n < 2) throw ConfigError(field, "needs at least 2 samples to interpolate");
  if (p < 1 || p > 256)
    throw ConfigError(field, "points per interval = " + std::to_string(p) + " (must be 1..256)");
  if (kind == InputInterpolation::kBandlimitedPeriodic) periodic = true;
  const int intervals = periodic ? n : n - 1;
  // Sample i with periodic wrap-around, or clamped at the ends.
  auto at = [&](int i) {
    if (periodic) return u[((i % n) + n) % n];
    return u[std::min(std::max(i, 0), n - 1)];
  };
  std::vector<double> out(static_cast<std::size_t>(intervals) * (p + 1));
  auto cell = [&](int k, int j) -> double& {
    return out[static_cast<std::size_t>(k) * (p + 1) + j];
  };
  switch (kind) {
    case InputInterpolation::kZoh:
      for (int k = 0; k < intervals; ++k)
        for (int j = 0; j <= p; ++j) cell(k, j) = u[k];
      return out;
    case InputInterpolation::kLinear:
      for (int k = 0; k < intervals; ++k)
        for (int j = 0; j <= p; ++j) {
          const double t = static_cast<double>(j) / p;
          cell(k, j) = at(k) + t * (at(k + 1) - at(k));
        }
      return out;
    case InputInterpolation::kCubic:
      for (int k = 0; k < intervals; ++k) {
        const bool cubic = periodic || (k >= 1 && k + 2 < n);
        const double p0 = at(k - 1), p1 = at(k), p2 = at(k + 1), p3 = at(k + 2);
        for (int j = 0; j <= p; ++j) {
          const double t = static_cast<double>(j) / p;
          cell(k, j) = !cubic ? p1 + t * (p2 - p1)
                              : 0.5 * (2.0 * p1 + (-p0 + p2) * t +
                                       (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t +
                                       (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t * t * t);
        }
      }
      return out;
    case InputInterpolation::kBandlimited:
    case InputInterpolation::kBandlimitedPeriodic:
      break;
    default:
      throw ConfigError(
          field, "= " + std::to_string(static_cast<int>(kind)) + " (unknown InputInterpolation)");
  }
  std::vector<double> fine;
  if (periodic) {
    if (LargestPrimeFactor(n) > 1000)
      throw ConfigError(field, "periodic bandlimited interpolation of " + std::to_string(n) +
                                   " samples: the length has the prime factor " +
                                   std::to_string(LargestPrimeFactor(n)) +
                                   " (slow FFT); trim the record or use 'bandlimited'");
    fine = UpsamplePeriodic(u, p);
    for (int k = 0; k < intervals; ++k)
      for (int j = 0; j <= p; ++j)
        cell(k, j) = fine[(static_cast<std::size_t>(k) * p + j) % fine.size()];
    for (int k = 0; k < intervals; ++k) {
      cell(k, 0) = u[k];
      cell(k, p) = u[(k + 1) % n];
    }
    return out;
  }
  // Detrend by the line through the ends, zero-pad to >= 2N (power of two), add the line back.
  const int len = NextPowerOfTwo(2 * n);
  std::vector<double> y(len, 0.0);
  const double a = u[0], slope = (u[n - 1] - u[0]) / (n - 1);
  for (int i = 0; i < n; ++i) y[i] = u[i] - (a + slope * i);
  fine = UpsamplePeriodic(y, p);
  for (int k = 0; k < intervals; ++k)
    for (int j = 0; j <= p; ++j) {
      const std::size_t m = static_cast<std::size_t>(k) * p + j;
      cell(k, j) = fine[m] + a + slope * (static_cast<double>(m) / p);
    }
  // Exact at the samples (removes FFT round-off there).
  for (int k = 0; k < intervals; ++k) {
    cell(k, 0) = u[k];
    cell(k, p) = u[k + 1];
  }
  return out;
}

}  // namespace activeseat
