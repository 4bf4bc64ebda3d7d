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

FitParameter MakeFitParameter(const std::string& name, double value, double lower, double upper,
                              bool fixed, double scale, double start_lower, double start_upper) {
  FitParameter p;
  p.name = name;
  p.value = value;
  p.lower = lower;
  p.upper = upper;
  p.fixed = fixed;
  p.scale = scale;
  p.start_lower = start_lower;
  p.start_upper = start_upper;
  return p;
}

void RequireParameterLayout(const std::vector<FitParameter>& params,
                            const std::vector<FitParameter>& reference, const std::string& field,
                            const std::string& model) {
  ValidateParameters(params, field);
  if (params.size() != reference.size())
    throw ConfigError(field, "has " + std::to_string(params.size()) + " entries (" + model +
                                 " has " + std::to_string(reference.size()) + ")");
  for (std::size_t i = 0; i < reference.size(); ++i)
    if (params[i].name != reference[i].name)
      throw ConfigError(field + "[" + std::to_string(i) + "]",
                        "is '" + params[i].name + "', expected '" + reference[i].name + "'");
}

void RequirePositiveLowerBound(const std::vector<FitParameter>& params, int index,
                               const std::string& field) {
  const FitParameter& p = params[index];
  if (p.lower <= 0.0)
    throw ConfigError(field + "." + p.name + ".lower",
                      "= " + FormatValue(p.lower) + " (must be > 0)");
}

void RequireParameterValues(const std::vector<double>& values,
                            const std::vector<FitParameter>& params) {
  if (values.size() != params.size())
    throw ConfigError("values", "has " + std::to_string(values.size()) + " entries, expected " +
                                    std::to_string(params.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    RequireFinite("values[" + std::to_string(i) + "] (" + params[i].name + ")", values[i]);
}

}  // namespace activeseat
