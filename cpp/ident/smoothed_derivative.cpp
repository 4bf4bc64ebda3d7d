#include "ident/smoothed_derivative.hpp"

#include <algorithm>
#include <string>

#include "common/config_error.hpp"
#include "ident/record_checks.hpp"

namespace activeseat {

std::vector<double> SmoothedDerivative(const std::vector<double>& t, const std::vector<double>& x,
                                       int half_window) {
  if (half_window < 1)
    throw ConfigError("half_window", "= " + std::to_string(half_window) + " (must be >= 1)");
  RequireLoggedTime("time_s", t, 2, false);
  RequireLoggedSignal("x", x, t.size());
  const int n = static_cast<int>(t.size());
  std::vector<double> d(n);
  d[0] = (x[1] - x[0]) / (t[1] - t[0]);
  d[n - 1] = (x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]);
  for (int k = 1; k < n - 1; ++k) {
    const int m = std::min({half_window, k, n - 1 - k});
    double tm = 0.0, xm = 0.0;
    for (int j = k - m; j <= k + m; ++j) {
      tm += t[j];
      xm += x[j];
    }
    tm /= (2 * m + 1);
    xm /= (2 * m + 1);
    double num = 0.0, den = 0.0;
    for (int j = k - m; j <= k + m; ++j) {
      num += (t[j] - tm) * (x[j] - xm);
      den += (t[j] - tm) * (t[j] - tm);
    }
    d[k] = num / den;
  }
  return d;
}

}  // namespace activeseat
