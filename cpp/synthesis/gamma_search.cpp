#include "synthesis/gamma_search.hpp"

#include <cmath>
#include <cstdio>

#include "common/config_error.hpp"

namespace activeseat {

GammaSearch SmallestFeasibleGamma(const std::function<bool(double)>& feasible,
                                  const std::vector<double>& grid, double rel_tol, double floor,
                                  double stop_above) {
  RequirePositive("rel_tol", rel_tol);
  RequirePositive("floor", floor);
  GammaSearch s;
  double lo = floor;
  for (double g : grid) {
    RequirePositive("gamma grid value", g);
    if (stop_above > 0.0 && lo >= stop_above) return s;  // cannot beat the incumbent
    ++s.evaluations;
    if (feasible(g)) {
      s.found = true;
      s.gamma = g;
      break;
    }
    lo = g;
  }
  if (!s.found) return s;
  lo = std::min(lo, s.gamma);
  double hi = s.gamma;
  while (hi - lo > rel_tol * hi) {
    const double mid = std::sqrt(lo * hi);
    ++s.evaluations;
    if (feasible(mid)) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  s.gamma = hi;
  s.below = lo == floor ? 0.0 : lo;
  return s;
}

std::string FormatG(double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", value);
  return buf;
}

}  // namespace activeseat
