#include "device/controller_slot.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "common/config_error.hpp"

namespace activeseat {

ControllerSlot::ControllerSlot(std::unique_ptr<AdaptiveWeightedController> initial)
    : sample_time_s_(initial ? initial->sample_time_s() : NAN) {
  if (!initial) throw ConfigError("controller", "null");
  slot_[0] = std::move(initial);
}

void ControllerSlot::Reset() noexcept { slot_[active_.load(std::memory_order_relaxed)]->Reset(); }

ControlOutput ControllerSlot::Step(const SensorSignals& s) noexcept {
  int p = pending_.load(std::memory_order_acquire);
  if (p >= 0 && pending_.compare_exchange_strong(p, -1, std::memory_order_acq_rel)) {
    active_.store(p, std::memory_order_release);
    slot_[p]->Reset();
    swaps_.fetch_add(1, std::memory_order_release);
  }
  return slot_[active_.load(std::memory_order_relaxed)]->Step(s);
}

std::string ControllerSlot::name() const {
  return slot_[active_.load(std::memory_order_acquire)]->name();
}

const AdaptiveWeightedSignals* ControllerSlot::signals() const noexcept {
  return &slot_[active_.load(std::memory_order_relaxed)]->signals();
}

bool ControllerSlot::Install(std::unique_ptr<AdaptiveWeightedController> next, double timeout_s) {
  if (!next) throw ConfigError("controller", "null");
  if (std::fabs(next->sample_time_s() - sample_time_s_) > 1e-9 * sample_time_s_)
    throw ConfigError("controller.sample_time_s", "= " + FormatValue(next->sample_time_s()) +
                                                      " (must equal the loop period " +
                                                      FormatValue(sample_time_s_) + ")");
  const int inactive = 1 - active_.load(std::memory_order_acquire);
  slot_[inactive] = std::move(next);  // the RT thread does not use this slot
  const std::uint64_t before = swaps_.load(std::memory_order_acquire);
  pending_.store(inactive, std::memory_order_release);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (swaps_.load(std::memory_order_acquire) != before) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  int p = inactive;
  if (pending_.compare_exchange_strong(p, -1, std::memory_order_acq_rel)) return false;
  // The RT thread took it just now.
  while (swaps_.load(std::memory_order_acquire) == before) std::this_thread::yield();
  return true;
}

}  // namespace activeseat
