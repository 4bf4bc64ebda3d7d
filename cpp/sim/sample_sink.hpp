// Where the simulator puts each recorded sample: a matrix (SimulationResult) or a streaming
// consumer that keeps only what it needs (the campaign metrics, sim/batch_runner.hpp).
#pragma once

#include "sim/simulation_result.hpp"

namespace activeseat {

/// Receives the recorded samples of one simulation in time order. Simulate() calls Record() at
/// every recorded sample instant t_k (every `record_every`-th sample and the last), with the
/// values of all kNumSimulationSignals signals in SimulationSignal order (same units as
/// SimulationResult::signals). The array is only valid during the call. Record() runs inside the
/// simulation loop: it must not throw and should not allocate.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// One sample at t_s [s]; `values[i]` is signal i (SimulationSignal).
  virtual void Record(double t_s, const double* values) noexcept = 0;
};

}  // namespace activeseat
