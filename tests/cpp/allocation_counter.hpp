// The allocation-counting hook of the RT-safety tests. The global operator new replacement and
// the counters are defined once, in test_runtime.cpp; any test file can count with them.
#pragma once

namespace activeseat::test_support {

/// While true, operator new (this thread) increments g_allocations.
extern thread_local bool g_counting;
extern thread_local long g_allocations;

/// Counts the C++ allocations made by this thread during its lifetime.
struct AllocationCounter {
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations; }
};

}  // namespace activeseat::test_support
