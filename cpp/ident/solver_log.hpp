// Internal: Ceres' glog output captured into the fit result instead of the process's stderr.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace activeseat::ident_detail {

/// While alive, collects the glog lines (Ceres warnings and errors) logged by the constructing
/// thread as "SEVERITY: message". The first capture also keeps glog off stderr for good: if the
/// host program has not initialised glog, it is initialised without log files and with stderr
/// only for FATAL (a host that initialised glog keeps its own settings; its sinks still see
/// the lines). Without glog (Ceres built with miniglog) it collects nothing.
class SolverLogCapture {
 public:
  SolverLogCapture();
  ~SolverLogCapture();
  SolverLogCapture(const SolverLogCapture&) = delete;
  SolverLogCapture& operator=(const SolverLogCapture&) = delete;

  /// The lines collected so far.
  std::vector<std::string> Lines() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace activeseat::ident_detail
