// The injectable time source of the RT loop: the real monotonic clock or a deterministic fake.
#pragma once

#include <cstdint>

namespace activeseat {

/// A monotonic time source with absolute sleeps. Both calls are RT-safe (noexcept, no allocation).
class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time [ns] on this clock's monotonic time line.
  virtual std::int64_t now_ns() noexcept = 0;
  /// Blocks until now_ns() >= t_ns (returns at once if that time has passed).
  virtual void sleep_until(std::int64_t t_ns) noexcept = 0;
};

/// CLOCK_MONOTONIC, with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) (restarted on EINTR),
/// so the loop's schedule is absolute and errors do not accumulate. RT-safe.
class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() noexcept override;
  void sleep_until(std::int64_t t_ns) noexcept override;
};

/// A deterministic clock for tests: time moves only when the loop sleeps (to the requested
/// instant) or when something calls advance(), e.g. a test backend that simulates a slow read.
/// Loop tests of 10^5 cycles therefore run in milliseconds and give identical results every run.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}
  std::int64_t now_ns() noexcept override { return now_; }
  /// Jumps to t_ns if it lies in the future.
  void sleep_until(std::int64_t t_ns) noexcept override {
    if (t_ns > now_) now_ = t_ns;
  }
  /// Moves time forward by dt_ns >= 0 (negative values are ignored: the clock is monotonic).
  void advance(std::int64_t dt_ns) noexcept {
    if (dt_ns > 0) now_ += dt_ns;
  }

 private:
  std::int64_t now_;
};

}  // namespace activeseat
