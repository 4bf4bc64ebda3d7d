#include "ident/fit_parameter.hpp"

#include <cmath>
#include <set>

#include "common/config_error.hpp"

namespace activeseat {

int FindParameter(const std::vector<FitParameter>& params, const std::string& name,
                  const std::string& field) {
  std::string known;
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (params[i].name == name) return static_cast<int>(i);
    known += (i ? ", " : "") + params[i].name;
  }
  throw ConfigError(field, "no parameter named '" + name + "' (known: " + known + ")");
}

void FixParameter(std::vector<FitParameter>* params, const std::string& name, double value) {
  FitParameter& p = (*params)[FindParameter(*params, name)];
  p.value = value;
  p.fixed = true;
}

void ValidateParameters(const std::vector<FitParameter>& params, const std::string& field) {
  std::set<std::string> seen;
  for (const auto& p : params) {
    const std::string f = field + "." + (p.name.empty() ? std::string("<unnamed>") : p.name);
    if (p.name.empty()) throw ConfigError(f, "a parameter has an empty name");
    if (!seen.insert(p.name).second) throw ConfigError(f, "the name is repeated");
    RequireFinite(f + ".value", p.value);
    if (std::isnan(p.lower) || std::isnan(p.upper) || !(p.lower < p.upper))
      throw ConfigError(f + ".lower", "= " + FormatValue(p.lower) + " with upper = " +
                                          FormatValue(p.upper) + " (must be lower < upper)");
    if (p.value < p.lower || p.value > p.upper)
      throw ConfigError(f + ".value", "= " + FormatValue(p.value) + " (outside the bounds [" +
                                          FormatValue(p.lower) + ", " + FormatValue(p.upper) +
                                          "])");
    RequirePositive(f + ".scale", p.scale);
    if (!p.fixed) {
      RequireFinite(f + ".start_lower", p.start_lower);
      RequireFinite(f + ".start_upper", p.start_upper);
      if (p.start_lower > p.start_upper)
        throw ConfigError(f + ".start_lower", "= " + FormatValue(p.start_lower) +
                                                  " > start_upper = " + FormatValue(p.start_upper));
    }
  }
}

}  // namespace activeseat
