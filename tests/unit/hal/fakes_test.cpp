// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "hal/fake/fake_camera.hpp"
#include "hal/fake/fake_projector.hpp"
#include "hal/fake/fake_strobe.hpp"
#include "hal/rig.hpp"

namespace fabmark::hal {
namespace {

TEST(FakeCamera, ServesFramesHoldsSlotsAndCountsSequence) {
  const CameraMode mode{4, 2, PixelFormat::grey, 1.0 / 60};
  std::vector<std::vector<std::byte>> images(2, std::vector<std::byte>(8));
  images[1][3] = std::byte{200};
  FakeCamera cam(mode, images, 2);
  EXPECT_FALSE(cam.wait(0).is_ok());  // not started
  ASSERT_TRUE(cam.start().is_ok());
  auto a = cam.wait(1000);
  auto b = cam.wait(2000);
  ASSERT_TRUE(a.is_ok() && b.is_ok());
  EXPECT_EQ(a->sequence, 0u);
  EXPECT_EQ(b->sequence, 1u);
  EXPECT_EQ(b->pixels[3], std::byte{200});
  EXPECT_GT(b->exposure_start_ns, a->exposure_start_ns);
  EXPECT_EQ(cam.wait(3000).status().code(), ErrorCode::busy);  // both slots held
  cam.release(*a);
  EXPECT_TRUE(cam.wait(4000).is_ok());
  cam.fail_next(1, ErrorCode::device_lost);
  EXPECT_EQ(cam.wait(5000).status().code(), ErrorCode::device_lost);
}

TEST(FakeProjector, DoubleBuffersAndFlipsAtVblank) {
  FakeProjector proj({8, 4, 60.0}, 2);
  auto buf = proj.acquire();
  ASSERT_TRUE(buf.is_ok());
  buf->pixels[0] = std::byte{7};
  ASSERT_TRUE(proj.present(*buf).is_ok());
  EXPECT_EQ(proj.present(*buf).code(), ErrorCode::busy);  // one flip pending at a time
  ASSERT_TRUE(proj.wait_vblank(0).is_ok());
  EXPECT_EQ(proj.front_index(), buf->index);
  EXPECT_EQ(proj.front_pixels()[0], std::byte{7});
  auto next = proj.acquire();
  ASSERT_TRUE(next.is_ok());
  EXPECT_NE(next->index, buf->index);  // never the buffer being scanned out
  proj.lose_device();
  EXPECT_EQ(proj.acquire().status().code(), ErrorCode::device_lost);
}

TEST(Rig, BundlesTheFiveDevices) {
  FakeStrobe strobe;
  EXPECT_FALSE(strobe.arm({0, 0}).is_ok());
  EXPECT_TRUE(strobe.arm({1'000'000, 0}).is_ok());
  EXPECT_EQ(strobe.arms(), 1u);
  Rig rig;
  EXPECT_FALSE(rig.complete());
  rig.ir = &strobe;
  EXPECT_FALSE(rig.complete());
}

}  // namespace
}  // namespace fabmark::hal
