// SPDX-License-Identifier: MIT
// V4l2Camera against an in-memory V4L2 device: format negotiation, controls,
// streaming, drop detection, timeouts and recovery from ENODEV with back-off.
#include "drivers/v4l2/v4l2_camera.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "drivers/v4l2/v4l2_controls.hpp"
#include "drivers/v4l2/v4l2_format.hpp"
#include "tests/unit/drivers/fake_v4l2.hpp"

namespace fabmark::drivers::v4l2 {
namespace {

using test::FakeV4l2;
using test::MockSys;
using ::testing::_;
using ::testing::HasSubstr;
using ::testing::NiceMock;

V4l2Config grey_vga() {
  V4l2Config c;
  c.path = "/dev/video0";
  c.mode = {640, 480, hal::PixelFormat::grey, 1.0 / 60.0};
  c.buffer_count = 4;
  return c;
}

class V4l2CameraTest : public ::testing::Test {
 protected:
  // A camera streaming with `config`, one frame already taken and given back.
  std::unique_ptr<V4l2Camera> streaming(const V4l2Config& config) {
    auto cam = V4l2Camera::open(sys, config);
    if (!cam || !(*cam)->start()) return nullptr;
    auto first = (*cam)->wait(device.clock_ns + ms_to_ns(100));
    if (!first) return nullptr;
    (*cam)->release(*first);
    return std::move(*cam);
  }
  // streaming(), reopening 10 ms after a loss.
  std::unique_ptr<V4l2Camera> streaming_quick_reopen() {
    V4l2Config config = grey_vga();
    config.reopen_backoff_ns = ms_to_ns(10);
    return streaming(config);
  }
  // The next wait reopens a lost camera and delivers a frame from the new stream.
  void expect_streams_again(V4l2Camera& c) {
    auto back = c.wait(device.clock_ns + ms_to_ns(100));
    ASSERT_TRUE(back) << back.status().c_str();
    EXPECT_EQ(c.stats().reopens, 1u);
    EXPECT_TRUE(device.streaming);
    c.release(*back);
  }

  FakeV4l2 device;
  NiceMock<MockSys> sys{device};
};

TEST_F(V4l2CameraTest, NegotiatesFormatSizeBuffersAndManualExposure) {
  V4l2Config c = grey_vga();
  c.exposure_us = 5000;
  auto cam = V4l2Camera::open(sys, c);
  ASSERT_TRUE(cam) << cam.status().c_str();
  EXPECT_EQ(device.pixelformat, V4L2_PIX_FMT_GREY);
  EXPECT_EQ(device.width, 640u);
  EXPECT_EQ(device.height, 480u);
  EXPECT_EQ((*cam)->buffer_count(), 4);
  EXPECT_EQ(device.mapped, 4);
  EXPECT_STREQ((*cam)->card(), "fake sensor");
  EXPECT_TRUE((*cam)->controls().auto_exposure_off);
  EXPECT_EQ(device.control_values[V4L2_CID_EXPOSURE_AUTO], V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(device.control_values[V4L2_CID_EXPOSURE_ABSOLUTE], 50);  // 100 us units
  EXPECT_FALSE((*cam)->controls().gain);  // the fake has no gain control: skipped, not an error
}

TEST_F(V4l2CameraTest, ManualGainTurnsAutoGainOffFirstAndIsClamped) {
  v4l2_queryctrl autogain{};
  autogain.id = V4L2_CID_AUTOGAIN;
  autogain.maximum = 1;
  v4l2_queryctrl gain{};
  gain.id = V4L2_CID_GAIN;
  gain.maximum = 255;
  device.controls[autogain.id] = autogain;
  device.controls[gain.id] = gain;
  V4l2Config c = grey_vga();
  c.gain = 300;
  auto cam = V4l2Camera::open(sys, c);
  ASSERT_TRUE(cam) << cam.status().c_str();
  EXPECT_TRUE((*cam)->controls().gain);
  EXPECT_EQ(device.control_values[V4L2_CID_AUTOGAIN], 0);
  EXPECT_EQ(device.control_values[V4L2_CID_GAIN], 255);
}

TEST_F(V4l2CameraTest, EachHalFormatNegotiatesItsFourcc) {
  for (auto f : {hal::PixelFormat::grey, hal::PixelFormat::y10, hal::PixelFormat::y16, hal::PixelFormat::yuyv}) {
    V4l2Config c = grey_vga();
    c.mode.format = f;
    auto cam = V4l2Camera::open(sys, c);
    ASSERT_TRUE(cam) << cam.status().c_str();
    EXPECT_EQ(device.pixelformat, fourcc_of(f));
    EXPECT_EQ(format_of_fourcc(device.pixelformat), f);
  }
  EXPECT_EQ(parse_format("y10"), hal::PixelFormat::y10);
  EXPECT_FALSE(parse_format("MJPG"));
}

TEST_F(V4l2CameraTest, SubstitutedFormatIsAnErrorNamingBoth) {
  device.formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_Y16};
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_FALSE(cam);
  EXPECT_EQ(cam.status().code(), ErrorCode::unsupported);
  EXPECT_THAT(cam.status().c_str(), HasSubstr("/dev/video0"));
  EXPECT_THAT(cam.status().c_str(), HasSubstr("VIDIOC_S_FMT"));
  EXPECT_THAT(cam.status().c_str(), HasSubstr("GREY"));
  EXPECT_THAT(cam.status().c_str(), HasSubstr("YUYV"));
  // Every format the camera lists (VIDIOC_ENUM_FMT), so the person can pick one.
  EXPECT_THAT(cam.status().c_str(), HasSubstr("the camera offers YUYV, Y16"));
  EXPECT_EQ(device.open_fds, 0);
}

TEST_F(V4l2CameraTest, AdjustedSizeIsAnError) {
  device.max_width = 320;
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_FALSE(cam);
  EXPECT_THAT(cam.status().c_str(), HasSubstr("asked for 640x480, driver chose 320x480"));
}

TEST_F(V4l2CameraTest, OpenFailureNamesPathCallAndErrno) {
  V4l2Config c = grey_vga();
  c.path = "/dev/v4l/by-id/usb-missing-video-index0";
  auto cam = V4l2Camera::open(sys, c);
  ASSERT_FALSE(cam);
  EXPECT_EQ(cam.status().code(), ErrorCode::not_found);
  EXPECT_STREQ(cam.status().c_str(),
               "/dev/v4l/by-id/usb-missing-video-index0: open: No such file or directory: is the device plugged in and "
               "its driver loaded?");
}

TEST_F(V4l2CameraTest, IoctlErrorsCarryTheCall) {
  device.fail_once(VIDIOC_REQBUFS, ENOMEM);
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_FALSE(cam);
  EXPECT_STREQ(cam.status().c_str(), "/dev/video0: VIDIOC_REQBUFS: Cannot allocate memory");
  EXPECT_EQ(device.open_fds, 0);
}

TEST_F(V4l2CameraTest, NotACaptureNodeIsUnsupported) {
  device.caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_FALSE(cam);
  EXPECT_EQ(cam.status().code(), ErrorCode::unsupported);
  EXPECT_THAT(cam.status().c_str(), HasSubstr("fake sensor"));
}

TEST_F(V4l2CameraTest, TooFewBuffersIsAnError) {
  device.max_buffers = 1;
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_FALSE(cam);
  EXPECT_THAT(cam.status().c_str(), HasSubstr("driver gave 1"));
}

TEST_F(V4l2CameraTest, FrameIntervalIsSetAndReadBack) {
  V4l2Config c = grey_vga();
  c.mode.frame_interval_s = 1.0 / 30.0;
  auto cam = V4l2Camera::open(sys, c);
  ASSERT_TRUE(cam);
  EXPECT_EQ(device.timeperframe.numerator, 1000u);
  EXPECT_EQ(device.timeperframe.denominator, 30000u);
  EXPECT_NEAR((*cam)->mode().frame_interval_s, 1.0 / 30.0, 1e-12);
}

TEST_F(V4l2CameraTest, StreamsFramesWithSequenceTimestampsAndRequeues) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam);
  V4l2Camera& c = **cam;
  ASSERT_TRUE(c.start());
  MonoNs last = 0;
  for (std::uint32_t i = 0; i < 10; ++i) {
    auto f = c.wait(device.clock_ns + ms_to_ns(100));
    ASSERT_TRUE(f) << f.status().c_str();
    EXPECT_EQ(f->sequence, i);
    EXPECT_GT(f->exposure_start_ns, last);
    last = f->exposure_start_ns;
    EXPECT_EQ(f->width, 640);
    EXPECT_EQ(f->stride, 640);
    EXPECT_EQ(f->pixels.size(), 640u * 480u);
    EXPECT_EQ(f->pixels[1000], static_cast<std::byte>(i));
    c.release(*f);
  }
  EXPECT_EQ(c.stats().frames, 10u);
  EXPECT_EQ(c.stats().dropped, 0u);
  EXPECT_EQ(device.queued.size(), 4u);  // every buffer back with the driver
  ASSERT_TRUE(c.stop());
  EXPECT_FALSE(device.streaming);
}

TEST_F(V4l2CameraTest, EndOfFrameTimestampsAreMovedToExposureStart) {
  device.buffer_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  auto f = (*cam)->wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(f);
  EXPECT_NEAR(static_cast<double>(device.clock_ns - f->exposure_start_ns), 1e9 / 60.0, 1000.0);
}

TEST_F(V4l2CameraTest, SequenceGapsCountAsDrops) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  V4l2Camera& c = **cam;
  auto a = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(a);
  c.release(*a);
  device.skip_frames(3);
  auto b = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(b);
  EXPECT_EQ(b->sequence, a->sequence + 4);
  EXPECT_EQ(c.stats().dropped, 3u);
}

TEST_F(V4l2CameraTest, NoFrameBeforeDeadlineIsTimeout) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  device.stalled = true;
  const MonoNs deadline = device.clock_ns + ms_to_ns(50);
  auto f = (*cam)->wait(deadline);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::timeout);
  EXPECT_GE(device.clock_ns, deadline);
  EXPECT_LT(device.clock_ns, deadline + ms_to_ns(2));
}

TEST_F(V4l2CameraTest, WaitBeforeStartIsAnError) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam);
  auto f = (*cam)->wait(device.clock_ns + ms_to_ns(10));
  EXPECT_EQ(f.status().code(), ErrorCode::invalid_argument);
}

TEST_F(V4l2CameraTest, DqbufEnodevClosesThenReopensWithDoublingBackoff) {
  V4l2Config config = grey_vga();
  config.reopen_backoff_ns = ms_to_ns(10);
  config.reopen_backoff_max_ns = ms_to_ns(40);
  auto cam = streaming(config);
  ASSERT_TRUE(cam);
  V4l2Camera& c = *cam;

  device.unplug();  // from now on every call on the old fd fails with ENODEV
  auto lost = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_FALSE(lost);
  EXPECT_EQ(lost.status().code(), ErrorCode::device_lost);
  EXPECT_THAT(lost.status().c_str(), HasSubstr("/dev/video0: VIDIOC_DQBUF: No such device"));
  EXPECT_TRUE(c.lost());
  EXPECT_EQ(device.open_fds, 0);  // closed at once, not on the next call
  EXPECT_EQ(device.mapped, 0);

  // Still unplugged: attempts 10, 20, 40, 40 ms apart (capped), within the deadline.
  device.sleeps.clear();
  const MonoNs t0 = device.clock_ns;
  EXPECT_CALL(sys, open(_, _)).Times(4);
  auto still = c.wait(t0 + ms_to_ns(115));
  ASSERT_FALSE(still);
  EXPECT_EQ(still.status().code(), ErrorCode::device_lost);
  // What lost the device stays in the message beside the reopens that failed.
  EXPECT_THAT(still.status().c_str(), HasSubstr("lost (/dev/video0: VIDIOC_DQBUF: No such device); "));
  EXPECT_THAT(still.status().c_str(), HasSubstr("4 reopen attempts"));
  ASSERT_GE(device.sleeps.size(), 4u);
  EXPECT_EQ(device.sleeps[0] - t0, ms_to_ns(10));
  EXPECT_EQ(device.sleeps[1] - device.sleeps[0], ms_to_ns(20));
  EXPECT_EQ(device.sleeps[2] - device.sleeps[1], ms_to_ns(40));
  EXPECT_EQ(device.sleeps[3] - device.sleeps[2], ms_to_ns(40));
  EXPECT_LE(device.clock_ns, t0 + ms_to_ns(115));
  ::testing::Mock::VerifyAndClearExpectations(&sys);

  device.replug();
  auto back = c.wait(device.clock_ns + ms_to_ns(500));
  ASSERT_TRUE(back) << back.status().c_str();
  EXPECT_FALSE(c.lost());
  EXPECT_EQ(c.stats().reopens, 1u);
  EXPECT_EQ(c.stats().reopen_attempts, 5u);
  EXPECT_TRUE(device.streaming);
  c.release(*back);
}

TEST_F(V4l2CameraTest, BrokenStreamIsReopenedAndStreamsAgain) {
  auto cam = streaming_quick_reopen();
  ASSERT_TRUE(cam);
  V4l2Camera& c = *cam;

  // The queue is broken: waiting on it again would fail for ever. The camera
  // closes it, and the next wait reopens and streams again.
  device.stream_broken = true;
  auto broken = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_FALSE(broken);
  EXPECT_THAT(broken.status().c_str(), HasSubstr("/dev/video0: VIDIOC_DQBUF: Input/output error"));
  // Closed, to be reopened: the caller is told the device was lost, not an I/O error.
  EXPECT_EQ(broken.status().code(), ErrorCode::device_lost);
  EXPECT_TRUE(c.lost());
  EXPECT_EQ(device.open_fds, 0);
  expect_streams_again(c);
}

// vb2 refuses QBUF with EIO on a broken queue as it refuses DQBUF. The frame
// released after the break is the first to find out (CI, the HIL machine: the
// daemon timed out on IR-left for ever, re-queueing into the broken stream).
TEST_F(V4l2CameraTest, BrokenStreamFoundByAReleaseIsReopened) {
  auto cam = streaming_quick_reopen();
  ASSERT_TRUE(cam);
  V4l2Camera& c = *cam;
  auto f = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(f);
  device.stream_broken = true;
  c.release(*f);
  EXPECT_TRUE(c.lost());
  EXPECT_EQ(device.open_fds, 0);
  expect_streams_again(c);
}

// The same, found when wait() re-queues a buffer whose earlier QBUF failed.
TEST_F(V4l2CameraTest, BrokenStreamFoundByARequeueInWaitIsDeviceLost) {
  auto cam = streaming_quick_reopen();
  ASSERT_TRUE(cam);
  V4l2Camera& c = *cam;
  auto f = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(f);
  device.fail_once(VIDIOC_QBUF, ENOMEM);
  c.release(*f);  // left with us, re-queued by the next wait
  device.stream_broken = true;
  auto broken = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.status().code(), ErrorCode::device_lost) << broken.status().c_str();
  EXPECT_THAT(broken.status().c_str(), HasSubstr("VIDIOC_QBUF: Input/output error"));
  EXPECT_TRUE(c.lost());
  expect_streams_again(c);
}

TEST_F(V4l2CameraTest, PollErrorOnUnplugIsDeviceLost) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  device.unplug();
  auto f = (*cam)->wait(device.clock_ns + ms_to_ns(100));
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::device_lost);
}

TEST_F(V4l2CameraTest, FrameHeldAcrossLossStaysMappedUntilReleased) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  V4l2Camera& c = **cam;
  auto held = c.wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(held);
  device.unplug();
  ASSERT_FALSE(c.wait(device.clock_ns + ms_to_ns(100)));
  EXPECT_EQ(device.mapped, 1);  // the pipeline may still read it
  device.replug();
  auto next = c.wait(device.clock_ns + ms_to_ns(500));
  ASSERT_TRUE(next) << next.status().c_str();
  EXPECT_NE(next->slot, held->slot);
  c.release(*held);  // the old generation's slot: unmapped, not queued on the new device
  EXPECT_EQ(device.mapped, 4);
  c.release(*next);
  EXPECT_EQ(device.queued.size(), 4u);
}

TEST_F(V4l2CameraTest, FailedRequeueOnReleaseIsRetriedByTheNextWait) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  auto f = (*cam)->wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(f);
  device.fail_once(VIDIOC_QBUF, ENOMEM);
  (*cam)->release(*f);
  EXPECT_EQ(device.queued.size(), 3u);
  auto g = (*cam)->wait(device.clock_ns + ms_to_ns(100));
  ASSERT_TRUE(g) << g.status().c_str();
  EXPECT_EQ(device.queued.size(), 3u);  // the failed one is back; the new frame is held
}

TEST_F(V4l2CameraTest, InterruptedIoctlIsRetried) {
  device.fail_once(VIDIOC_S_FMT, EINTR);
  auto cam = V4l2Camera::open(sys, grey_vga());
  EXPECT_TRUE(cam) << cam.status().c_str();
}

TEST_F(V4l2CameraTest, ErrorFlaggedBufferIsRecycledAndCounted) {
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam && (*cam)->start());
  device.buffer_flags |= V4L2_BUF_FLAG_ERROR;
  auto f = (*cam)->wait(device.clock_ns + ms_to_ns(20));
  ASSERT_FALSE(f);
  EXPECT_EQ((*cam)->stats().dropped, 1u);
  EXPECT_EQ(device.queued.size(), 4u);
}

TEST_F(V4l2CameraTest, FindsPrivateControlByName) {
  v4l2_queryctrl loop{};
  loop.id = 0x00f00000 + 0x42;
  std::strcpy(reinterpret_cast<char*>(loop.name), "Loop Video");
  device.controls[loop.id] = loop;
  auto cam = V4l2Camera::open(sys, grey_vga());
  ASSERT_TRUE(cam);
  auto id = find_control(sys, (*cam)->fd(), "/dev/video0", "Loop Video");
  ASSERT_TRUE(id) << id.status().c_str();
  EXPECT_EQ(*id, loop.id);
  auto none = find_control(sys, (*cam)->fd(), "/dev/video0", "Nope");
  EXPECT_EQ(none.status().code(), ErrorCode::not_found);
}

}  // namespace
}  // namespace fabmark::drivers::v4l2
