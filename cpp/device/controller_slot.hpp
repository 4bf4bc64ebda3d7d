// A double-buffered controller for the rig daemon: a new controller is built off the RT thread and
// swapped in by the RT thread at the start of a Step (between cycles), with no allocation or free
// on the RT thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "device/rt_loop.hpp"
#include "runtime/adaptive_weighted_controller.hpp"

namespace activeseat {

/// Two controller slots and an atomic hand-over. The RT thread only calls Step (and signals());
/// the one control thread calls Install. Install puts the new controller into the inactive slot
/// (destroying the controller that was there, which the RT thread no longer uses), publishes it
/// and waits until the RT thread's next Step took it. Step: if a controller is pending it becomes
/// the active one (Reset first, so its filters start from the first sample), then steps it.
/// Step, sample_time_s and signals are RT-safe; Install is not.
class ControllerSlot final : public Controller, public ControllerSignalSource {
 public:
  /// `initial` must not be null; its sample time is the slot's for ever.
  explicit ControllerSlot(std::unique_ptr<AdaptiveWeightedController> initial);

  void Reset() noexcept override;
  ControlOutput Step(const SensorSignals& sensors) noexcept override;
  std::string name() const override;
  double sample_time_s() const noexcept override { return sample_time_s_; }
  const AdaptiveWeightedSignals* signals() const noexcept override;

  /// Hands `next` to the RT thread; true once the RT thread's Step took it (within `timeout_s`).
  /// On timeout the hand-over is withdrawn (the old controller keeps running) and false is
  /// returned. ConfigError if `next` is null or its sample time differs.
  bool Install(std::unique_ptr<AdaptiveWeightedController> next, double timeout_s);
  /// Controllers taken over by the RT thread so far.
  std::uint64_t swaps() const noexcept { return swaps_.load(std::memory_order_acquire); }

 private:
  std::unique_ptr<AdaptiveWeightedController> slot_[2];
  const double sample_time_s_;
  std::atomic<int> active_{0};
  std::atomic<int> pending_{-1};
  std::atomic<std::uint64_t> swaps_{0};
};

}  // namespace activeseat
