#include "plant/natural_spline.hpp"

namespace activeseat {

std::vector<double> NaturalSplineSecondDerivatives(const std::vector<double>& t,
                                                   const std::vector<double>& y) {
  const std::size_t n = t.size();
  std::vector<double> m(n, 0.0);
  if (n < 3) return m;
  std::vector<double> c_prime(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {  // forward sweep; m[0] = c_prime[0] = 0
    const double h0 = t[i] - t[i - 1];
    const double h1 = t[i + 1] - t[i];
    const double rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    const double denominator = 2.0 * (h0 + h1) - h0 * c_prime[i - 1];
    m[i] = (rhs - h0 * m[i - 1]) / denominator;
    c_prime[i] = h1 / denominator;
  }
  for (std::size_t i = n - 2; i >= 2; --i) m[i - 1] -= c_prime[i - 1] * m[i];
  return m;
}

double CubicSplineValue(const std::vector<double>& t, const std::vector<double>& y,
                        const std::vector<double>& m, std::size_t i, double t_eval) {
  const double h = t[i + 1] - t[i];
  const double a = (t[i + 1] - t_eval) / h;
  const double b = 1.0 - a;
  return a * y[i] + b * y[i + 1] +
         ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0;
}

}  // namespace activeseat
