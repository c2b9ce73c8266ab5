// SPDX-License-Identifier: MIT
#include "platform/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "platform/allocation_counter.hpp"

namespace fabmark {
namespace {

using Slot = std::array<std::uint32_t, 4096>;  // large enough that a torn copy would show

TEST(TripleBuffer, NothingBeforeTheFirstPublishThenTheNewestOnly) {
  TripleBuffer<int> b;
  EXPECT_EQ(b.take(), nullptr);
  b.back() = 1;
  b.publish();
  b.back() = 2;
  b.publish();
  const int* v = b.take();
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(*v, 2);         // 1 was overtaken
  EXPECT_EQ(*b.take(), 2);  // nothing newer: the same slot again
  b.back() = 3;
  b.publish();
  EXPECT_EQ(*b.take(), 3);
}

TEST(TripleBuffer, AReaderRacingTheWriterNeverSeesATornOrOlderSlotAndNothingIsAllocated) {
  TripleBuffer<Slot> b;
  constexpr std::uint32_t kValues = 20000;
  std::atomic<bool> done{false};
  std::uint64_t allocations = 1;
  std::thread writer([&] {
    // Counted (whole process) while both sides run; the thread's own start-up is not.
    AllocationCounter::start();
    for (std::uint32_t v = 1; v <= kValues; ++v) {
      b.back().fill(v);
      b.publish();
    }
    allocations = AllocationCounter::stop();
    done = true;
  });
  std::uint32_t last = 0, torn = 0, backwards = 0, seen = 0;
  while (!done.load() || last < kValues) {
    const Slot* s = b.take();
    if (s == nullptr) continue;
    const std::uint32_t v = (*s)[0];
    for (const std::uint32_t w : *s) torn += w != v ? 1 : 0;
    backwards += v < last ? 1 : 0;
    seen += v != last ? 1 : 0;
    last = v;
  }
  writer.join();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kValues);  // the last value published is the one read last
  EXPECT_GT(seen, 0u);
}

}  // namespace
}  // namespace fabmark
