// A single-producer/single-consumer ring for the RT loop's log records: never silently lossy
// (a push into a full ring is refused and counted as an overflow).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "common/config_error.hpp"

namespace activeseat {

/// Fixed-capacity SPSC queue of trivially copyable records. The RT thread pushes, one other
/// thread pops. push() never blocks and never allocates: when the ring is full the record is
/// not stored and overflows() counts it (it is never lost silently; the consumer reports the
/// counter). Memory is allocated once, in the constructor. Indices are monotonically increasing
/// 64-bit counters (head = records pushed, tail = records popped) published with release/acquire
/// ordering, so each record is fully written before the consumer can see it. RT-safe on the
/// producer side (push) and wait-free on both sides.
template <class T>
class LogRing {
 public:
  /// `capacity` >= 1 records (ConfigError otherwise).
  explicit LogRing(std::size_t capacity) : capacity_(capacity) {
    if (capacity < 1) throw ConfigError("capacity", "= 0 (must be >= 1)");
    buf_.reset(new T[capacity]);
  }
  LogRing(const LogRing&) = delete;
  LogRing& operator=(const LogRing&) = delete;

  /// Producer: appends `record`; false (and overflows() + 1) if the ring is full. RT-safe.
  bool push(const T& record) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= capacity_) {
      overflows_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buf_[head % capacity_] = record;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: removes the oldest record into `record`; false if the ring is empty.
  bool pop(T& record) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    record = buf_[tail % capacity_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Records currently queued (exact when called from either side while the other is idle).
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }
  std::size_t capacity() const noexcept { return capacity_; }
  /// Records accepted by push() since construction.
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }
  /// Records refused by push() because the ring was full.
  std::uint64_t overflows() const noexcept { return overflows_.load(std::memory_order_relaxed); }

 private:
  const std::size_t capacity_;
  std::unique_ptr<T[]> buf_;
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace activeseat
