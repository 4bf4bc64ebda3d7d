#include "ident/fine_grid.hpp"

namespace activeseat {

std::vector<double> FineGrid(const std::vector<double>& y, int p) {
  const int n = static_cast<int>(y.size());
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(n - 1) * p + 1);
  for (int k = 0; k + 1 < n; ++k) {
    const bool cubic = k >= 1 && k + 2 < n;
    for (int j = 0; j < p; ++j) {
      const double t = static_cast<double>(j) / p;
      if (!cubic) {
        out.push_back(y[k] + t * (y[k + 1] - y[k]));
        continue;
      }
      const double p0 = y[k - 1], p1 = y[k], p2 = y[k + 1], p3 = y[k + 2];
      out.push_back(0.5 *
                    (2.0 * p1 + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t +
                     (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t * t * t));
    }
  }
  out.push_back(y[n - 1]);
  return out;
}

}  // namespace activeseat
