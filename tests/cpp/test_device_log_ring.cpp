// The SPSC log ring: lossless in order across two threads, overflow counted, never silent.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "allocation_counter.hpp"
#include "device/log_ring.hpp"

namespace activeseat {
namespace {

struct Rec {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 7> payload{};  // a function of seq, to detect torn records
};

Rec Make(std::uint64_t i) {
  Rec r;
  r.seq = i;
  for (std::size_t j = 0; j < r.payload.size(); ++j) r.payload[j] = i * 2654435761u + j;
  return r;
}

TEST(DeviceLogRing, TwoThreadsEveryRecordInOrderUntorn) {
  constexpr std::uint64_t kN = 1000000;
  LogRing<Rec> ring(256);  // small, so the producer often finds it full
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      const Rec r = Make(i);
      while (!ring.push(r)) {
        ++refused;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0, torn = 0, out_of_order = 0;
  Rec r;
  while (expected < kN) {
    if (!ring.pop(r)) continue;
    if (r.seq != expected) ++out_of_order;
    if (r.payload != Make(r.seq).payload) ++torn;
    expected = r.seq + 1;
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(ring.pushed(), kN);
  EXPECT_EQ(ring.overflows(), refused);  // every refused push was counted
  EXPECT_FALSE(ring.pop(r));
}

TEST(DeviceLogRing, FullRingCountsEveryRefusedRecord) {
  LogRing<Rec> ring(100);
  int accepted = 0;
  for (int i = 0; i < 250; ++i) accepted += ring.push(Make(i));
  EXPECT_EQ(accepted, 100);
  EXPECT_EQ(ring.size(), 100u);
  EXPECT_EQ(ring.overflows(), 150u);
  Rec r;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(ring.pop(r));
    EXPECT_EQ(r.seq, static_cast<std::uint64_t>(i));  // the oldest are kept, none overwritten
  }
  EXPECT_FALSE(ring.pop(r));
  EXPECT_TRUE(ring.push(Make(1000)));  // space again
}

TEST(DeviceLogRing, PushAllocatesNothing) {
  LogRing<Rec> ring(64);
  Rec r;
  test_support::AllocationCounter count;
  for (int i = 0; i < 10000; ++i) {
    ring.push(Make(i));
    if (i % 2) ring.pop(r);
  }
  EXPECT_EQ(count.count(), 0);
  EXPECT_GT(ring.overflows(), 0u);
}

}  // namespace
}  // namespace activeseat
