// SPDX-License-Identifier: MIT
// The simulated cameras' frame buffers: handed out until released, busy (with the
// device named) when all are held, views that describe the image exactly.
#include "app/sim/frame_slots.hpp"

#include <gtest/gtest.h>

#include <string>

namespace fabmark::sim {
namespace {

TEST(FrameSlots, HandsOutUntilReleasedAndReportsBusyByName) {
  FrameSlots slots(2, 960, 1280, CV_16UC1);
  auto a = slots.free_slot("cam");
  ASSERT_TRUE(a.is_ok());
  slots.image(*a).setTo(cv::Scalar(513));
  const hal::FrameView fa = slots.hand_out(*a, hal::PixelFormat::y10, 1000, 7);
  EXPECT_EQ(fa.slot, static_cast<int>(*a));
  EXPECT_EQ(fa.width, 1280);
  EXPECT_EQ(fa.height, 960);
  EXPECT_EQ(fa.stride, 2560);
  EXPECT_EQ(fa.pixels.size(), 2560u * 960u);
  EXPECT_EQ(fa.sequence, 7u);
  EXPECT_EQ(fa.exposure_start_ns, 1000);
  EXPECT_EQ(fa.format, hal::PixelFormat::y10);
  // The view is the image's memory: 513 = 0x0201, little endian.
  EXPECT_EQ(fa.line(959)[2 * 1279], std::byte{0x01});
  EXPECT_EQ(fa.line(959)[2 * 1279 + 1], std::byte{0x02});

  auto b = slots.free_slot("cam");
  ASSERT_TRUE(b.is_ok());
  EXPECT_NE(*b, *a);
  // Not handed out yet (a render that failed): still free.
  EXPECT_EQ(*slots.free_slot("cam"), *b);
  const hal::FrameView fb = slots.hand_out(*b, hal::PixelFormat::y10, 2000, 8);

  const auto none = slots.free_slot("sim camera");
  ASSERT_FALSE(none.is_ok());
  EXPECT_EQ(none.status().code(), ErrorCode::busy);
  EXPECT_NE(std::string(none.status().c_str()).find("sim camera: all 2 slots held"), std::string::npos);

  // A frame that is not one of ours changes nothing; releasing one frees its slot.
  hal::FrameView foreign = fb;
  foreign.slot = 5;
  slots.release(foreign);
  foreign.slot = -1;
  slots.release(foreign);
  EXPECT_FALSE(slots.free_slot("cam").is_ok());
  slots.release(fa);
  auto again = slots.free_slot("cam");
  ASSERT_TRUE(again.is_ok());
  EXPECT_EQ(*again, *a);
}

}  // namespace
}  // namespace fabmark::sim
