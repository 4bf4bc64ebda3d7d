// The line search over γ shared by the synthesis (Theorem 2) and the analysis (Theorem 1):
// a coarse scan to the first feasible value, then geometric bisection (math.md §3.5).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace activeseat {

/// Outcome of SmallestFeasibleGamma.
struct GammaSearch {
  bool found = false;  ///< some γ of the scan was feasible
  double gamma = 0.0;  ///< smallest feasible γ found (valid if found)
  double below = 0.0;  ///< largest γ < gamma tested infeasible (0 if none), the bracket's lower end
  int evaluations = 0;  ///< number of calls of the feasibility test
};

/// Smallest γ with `feasible(γ)` true: scans `grid` (ascending, > 0) to the first feasible value,
/// then bisects geometrically between it and the previous grid value (or `floor` for the first)
/// until the bracket is narrower than rel_tol·γ. Feasibility need not be monotone in γ (in
/// Theorems 1–2, β = γ²·w_max tightens the constraints as γ grows), so the result is "feasible,
/// and infeasible just below within rel_tol", not a global minimum. If `stop_above` > 0 the
/// scan gives up once a grid value ≥ stop_above has tested infeasible (no γ of the remaining
/// brackets can beat an incumbent at stop_above).
GammaSearch SmallestFeasibleGamma(const std::function<bool(double)>& feasible,
                                  const std::vector<double>& grid, double rel_tol,
                                  double floor = 1e-3, double stop_above = 0.0);

/// "%.6g" formatting for messages.
std::string FormatG(double value);

}  // namespace activeseat
