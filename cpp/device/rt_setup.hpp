// Process and thread set-up for real-time operation: memory locking, stack prefaulting,
// SCHED_FIFO and CPU pinning (design notes §4).
#pragma once

#include <pthread.h>

#include <functional>
#include <string>

namespace activeseat {

/// What PrepareRealtime obtained.
struct RtCapabilities {
  bool memory_locked = false;   ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  bool fifo_permitted = false;  ///< a thread may be created with SCHED_FIFO at the priority
  std::string message;          ///< human-readable summary (what failed and why)
};

/// Locks all current and future memory (mlockall) and probes, with a short-lived thread, whether
/// SCHED_FIFO at `priority` (1..99) is permitted; priority 0 skips the probe (fifo_permitted
/// false, "not requested"). Never throws.
RtCapabilities PrepareRealtime(int priority);

/// Touches `bytes` of the calling thread's stack, so that later page faults do not happen in the
/// RT cycle. Call at the start of the RT thread.
void PrefaultStack(std::size_t bytes = 256 * 1024);

/// A thread with an explicit scheduling policy: SCHED_FIFO at `priority` if priority > 0 (else
/// SCHED_OTHER), pinned to `cpu` if >= 0.
class RtThread {
 public:
  RtThread() = default;
  ~RtThread();
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;
  /// Starts `fn`; false (and `*message`) if the thread could not be created with those settings.
  bool Start(std::function<void()> fn, int priority, int cpu, std::string* message);
  /// Waits for the thread to end (idempotent).
  void Join();

 private:
  static void* Trampoline(void* self);
  std::function<void()> fn_;
  pthread_t thread_{};
  bool started_ = false;
};

}  // namespace activeseat
