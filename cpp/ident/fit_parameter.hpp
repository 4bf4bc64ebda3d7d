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
  double start_upper = 0.0;  ///< upper end of the start range [unit of the name]
};

/// Index of `name` in `params`; throws ConfigError("<field>", ...) naming the unknown name and
/// listing the known ones.
int FindParameter(const std::vector<FitParameter>& params, const std::string& name,
                  const std::string& field = "parameters");

/// Validates names (unique, non-empty), finite bounds order, value within bounds, scale > 0 and
/// the start range; `field` prefixes the ConfigError field names.
void ValidateParameters(const std::vector<FitParameter>& params, const std::string& field);

/// A parameter row of a model's default table (value, bounds [lower, upper], fixed, scale and the
/// start range [start_lower, start_upper]; see FitParameter).
FitParameter MakeFitParameter(const std::string& name, double value, double lower, double upper,
                              bool fixed, double scale, double start_lower, double start_upper);

/// ValidateParameters(params, field), then throws ConfigError unless `params` are the rows of
/// `reference` (a model's default table) in number ("<field>": "has N entries (<model> has M)")
/// and names, in order ("<field>[i]": "is 'a', expected 'b'").
void RequireParameterLayout(const std::vector<FitParameter>& params,
                            const std::vector<FitParameter>& reference, const std::string& field,
                            const std::string& model);

/// Throws ConfigError("<field>.<name>.lower", ...) unless params[index].lower > 0 (masses,
/// v_ε: a division by the parameter must stay defined over its whole range).
void RequirePositiveLowerBound(const std::vector<FitParameter>& params, int index,
                               const std::string& field);

/// Throws ConfigError("values", ...) unless `values` has one entry per parameter of `params`,
/// and ConfigError("values[i] (<name>)", ...) for the first non-finite one.
void RequireParameterValues(const std::vector<double>& values,
                            const std::vector<FitParameter>& params);

}  // namespace activeseat
