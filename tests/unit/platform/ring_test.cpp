// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "platform/allocation_counter.hpp"
#include "platform/mailbox.hpp"
#include "platform/period_stats.hpp"
#include "platform/spsc_ring.hpp"

namespace fabmark {
namespace {

TEST(SpscRing, FifoOrderFullAndEmpty) {
  SpscRing<int, 4> ring;
  EXPECT_FALSE(ring.pop().has_value());
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));  // full
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ring.pop().value(), i);
  EXPECT_FALSE(ring.pop().has_value());
}

TEST(SpscRing, PopLatestDropsTheBacklog) {
  SpscRing<int, 8> ring;
  for (int i = 0; i < 5; ++i) ring.push(i);
  std::size_t dropped = 0;
  EXPECT_EQ(ring.pop_latest(dropped).value(), 4);
  EXPECT_EQ(dropped, 4u);
  EXPECT_TRUE(ring.empty_approx());
}

TEST(SpscRing, TwoThreadsTransferEveryItemInOrderWithoutAllocating) {
  SpscRing<std::uint64_t, 64> ring;
  constexpr std::uint64_t kItems = 200000;
  std::atomic<bool> go{false};
  std::thread producer([&] {
    while (!go.load()) {
    }
    for (std::uint64_t i = 1; i <= kItems;) {
      if (ring.push(i)) ++i;
    }
  });
  // Count only the transfer: thread creation allocates its own state.
  AllocationCounter::start();
  go = true;
  std::uint64_t expected = 1, sum = 0;
  while (expected <= kItems) {
    if (auto v = ring.pop()) {
      ASSERT_EQ(*v, expected);
      sum += *v;
      ++expected;
    }
  }
  const std::uint64_t allocations = AllocationCounter::stop();
  producer.join();
  EXPECT_EQ(sum, kItems * (kItems + 1) / 2);
  EXPECT_EQ(allocations, 0u);
}

struct Pose6 {
  double v[6];
};

TEST(Mailbox, LateReaderGetsTheNewestValueNeverATornOne) {
  Mailbox<Pose6> box;
  Pose6 out{};
  EXPECT_FALSE(box.read(out));
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int i = 1; i <= 100000; ++i) {
      Pose6 p;
      for (double& x : p.v) x = i;
      box.publish(p);
    }
    done = true;
  });
  double last = 0;
  while (!done) {
    if (box.read(out)) {
      for (double x : out.v) ASSERT_EQ(x, out.v[0]);  // all six from one publish
      ASSERT_GE(out.v[0], last);                      // never goes back in time
      last = out.v[0];
    }
  }
  writer.join();
  std::uint64_t version = 0;
  ASSERT_TRUE(box.read(out, &version));
  EXPECT_EQ(out.v[0], 100000);
  EXPECT_EQ(version, 100000u);
}

TEST(DurationHistogram, PercentilesAreExactToOneBin) {
  DurationHistogram h;
  for (int i = 1; i <= 100; ++i) h.add(ms_to_ns(i * 0.1));  // 0.1 .. 10 ms
  EXPECT_NEAR(h.percentile_ms(0.5), 5.0, 0.011);
  EXPECT_NEAR(h.percentile_ms(0.99), 9.9, 0.011);
  EXPECT_NEAR(h.max_ms(), 10.0, 1e-9);
  EXPECT_EQ(h.count(), 100u);
}

TEST(AllocationCounter, SeesNewAndMalloc) {
  AllocationCounter::start();
  // volatile: the compiler may otherwise drop a new/delete pair entirely.
  int* volatile p = new int(3);
  void* volatile q = std::malloc(100);
  const std::uint64_t n = AllocationCounter::stop();
  delete p;
  std::free(q);
  EXPECT_GE(n, AllocationCounter::counts_malloc() ? 2u : 1u);
}

}  // namespace
}  // namespace fabmark
