#include "ident/fit_result.hpp"

#include "common/config_error.hpp"

namespace activeseat {

const char* FitStatusName(FitStatus status) {
  switch (status) {
    case FitStatus::kNotRun:
      return "not_run";
    case FitStatus::kConverged:
      return "converged";
    case FitStatus::kNoConvergence:
      return "no_convergence";
    case FitStatus::kNotIdentifiable:
      return "not_identifiable";
    case FitStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

namespace {
std::size_t IndexOf(const FitResult& r, const std::string& name) {
  for (std::size_t i = 0; i < r.names.size(); ++i)
    if (r.names[i] == name) return i;
  throw ConfigError("name", "no parameter named '" + name + "' in the fit result");
}
}  // namespace

double FitResult::Value(const std::string& name) const { return values.at(IndexOf(*this, name)); }

double FitResult::StdError(const std::string& name) const {
  return std_errors.at(IndexOf(*this, name));
}

}  // namespace activeseat
