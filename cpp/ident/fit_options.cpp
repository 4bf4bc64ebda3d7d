#include "ident/fit_options.hpp"

#include <string>

#include "common/config_error.hpp"

namespace activeseat {

void Validate(const FitOptions& o) {
  const int loss = static_cast<int>(o.loss);
  if (loss < 0 || loss > 2)
    throw ConfigError("options.loss", "= " + std::to_string(loss) + " (unknown LossKind)");
  RequirePositive("options.loss_scale", o.loss_scale);
  if (o.max_iterations < 1)
    throw ConfigError("options.max_iterations",
                      "= " + std::to_string(o.max_iterations) + " (must be >= 1)");
  RequirePositive("options.function_tolerance", o.function_tolerance);
  RequirePositive("options.gradient_tolerance", o.gradient_tolerance);
  RequirePositive("options.parameter_tolerance", o.parameter_tolerance);
  if (o.num_starts < 1)
    throw ConfigError("options.num_starts",
                      "= " + std::to_string(o.num_starts) + " (must be >= 1)");
  if (o.screening_iterations < 1)
    throw ConfigError("options.screening_iterations",
                      "= " + std::to_string(o.screening_iterations) + " (must be >= 1)");
  const int kind = static_cast<int>(o.std_errors);
  if (kind < 0 || kind > 1)
    throw ConfigError("options.std_errors",
                      "= " + std::to_string(kind) + " (unknown StdErrorKind)");
  if (o.hac_lag < 0)
    throw ConfigError("options.hac_lag", "= " + std::to_string(o.hac_lag) + " (must be >= 0)");
  if (!(o.identifiability_rcond > 0.0 && o.identifiability_rcond < 1.0))
    throw ConfigError("options.identifiability_rcond",
                      "= " + FormatValue(o.identifiability_rcond) + " (must be in (0, 1))");
}

}  // namespace activeseat
