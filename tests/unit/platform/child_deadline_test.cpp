// SPDX-License-Identifier: MIT
#include "platform/child_deadline.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

namespace fabmark {
namespace {

TEST(ChildDeadline, WorkThatReturnsIsReportedReturned) {
  int calls = 0;
  const auto r = run_in_child_within(std::chrono::milliseconds(5000), [&calls] { ++calls; });
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  EXPECT_EQ(*r, ChildOutcome::returned);
  EXPECT_EQ(calls, 0);  // the work ran in the child's copy of memory, not here
}

TEST(ChildDeadline, WorkThatThrowsIsReportedReturned) {
  // The caller runs the work itself next and sees the exception there.
  const auto r = run_in_child_within(std::chrono::milliseconds(5000), [] { throw std::runtime_error("x"); });
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  EXPECT_EQ(*r, ChildOutcome::returned);
}

TEST(ChildDeadline, WorkThatNeverReturnsIsKilledAtTheDeadline) {
  const auto r = run_in_child_within(std::chrono::milliseconds(100), [] {
    std::atomic<int> spin{0};
    for (;;) spin.fetch_add(1, std::memory_order_relaxed);  // a loop the compiler may not remove
  });
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  EXPECT_EQ(*r, ChildOutcome::timed_out);
}

}  // namespace
}  // namespace fabmark
