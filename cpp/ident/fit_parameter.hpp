// One scalar parameter of an identification problem: value, bounds, fixed flag, start range.
#pragma once

#include <string>
#include <vector>

namespace activeseat {

/// A named scalar parameter of a fit (component or plant model). Plain data; the fit validates it
/// (FitParameter fields are named `<parameter>.<field>` in ConfigError messages).
struct FitParameter {
  std::string name;      ///< e.g. "alpha_N_per_m" (SI unit in the name, as in PlantParams)
  double value = 0.0;    ///< initial guess, or the fixed value when `fixed` [unit of the name]
  double lower = -1e30;  ///< lower bound, < upper; the initial value must lie within the bounds
  double upper = 1e30;   ///< upper bound
  bool fixed = false;    ///< true: held at `value`, excluded from the fit and the covariance
  /// Typical magnitude [unit of the name], > 0: the solver works on value/scale, so that all
  /// unknowns are O(1). It does not change the optimum, only the conditioning.
  double scale = 1.0;
  /// Range of the multi-start draws (FitOptions::num_starts > 1) [unit of the name], within the
  /// bounds. Drawn log-uniformly when 0 < start_lower and start_upper/start_lower >= 10,
  /// uniformly otherwise.
  double start_lower = 0.0;
  double start_upper = 0.0;
};

/// Index of `name` in `params`; throws ConfigError("<field>", ...) naming the unknown name and
/// listing the known ones.
int FindParameter(const std::vector<FitParameter>& params, const std::string& name,
                  const std::string& field = "parameters");

/// Sets `name` to `value` and fixes it (the usual way to switch a term off, with value 0).
void FixParameter(std::vector<FitParameter>* params, const std::string& name, double value);

/// Validates names (unique, non-empty), finite bounds order, value within bounds, scale > 0 and
/// the start range; `field` prefixes the ConfigError field names.
void ValidateParameters(const std::vector<FitParameter>& params, const std::string& field);

}  // namespace activeseat
