// SPDX-License-Identifier: MIT
// Camera frames in every format a V4L2 camera may deliver, read by the tracker
// (8-bit grey) and the closed loop (8-bit RGB): exact bytes, and refusals.
#include "app/pipeline/frame_convert.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace fabmark::pipeline {
namespace {

// A 4x2 frame in `format` with `stride` bytes a line, filled from `bytes` per line.
struct Frame {
  std::vector<std::byte> data;
  hal::FrameView view;
  Frame(hal::PixelFormat format, int width, int height, int stride, const std::vector<std::uint8_t>& line) {
    data.assign(static_cast<std::size_t>(stride * height), std::byte{0xee});  // padding is never read
    for (int y = 0; y < height; ++y) std::memcpy(data.data() + y * stride, line.data(), line.size());
    view = hal::FrameView{data, width, height, stride, format, 0, 0, 0, 0};
  }
};

std::vector<std::uint8_t> words(std::initializer_list<int> values) {  // 16-bit little endian
  std::vector<std::uint8_t> out;
  for (int v : values) {
    out.push_back(static_cast<std::uint8_t>(v & 0xff));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  return out;
}

TEST(FrameConvert, GreyIsWrappedWithoutCopy) {
  Frame f(hal::PixelFormat::grey, 4, 2, 8, {1, 2, 3, 4});
  cv::Mat scratch(2, 4, CV_8UC1);
  const cv::Mat g = to_grey8(f.view, scratch);
  EXPECT_EQ(static_cast<const void*>(g.data), static_cast<const void*>(f.data.data()));
  EXPECT_EQ(g.step[0], 8u);
  EXPECT_EQ(g.at<std::uint8_t>(1, 3), 4);
}

TEST(FrameConvert, WideLuminanceIsScaledToItsOwnFullScale) {
  // Full scale of each format maps to 255, half scale to 128 (rounded).
  struct Case {
    hal::PixelFormat format;
    int full;
  };
  for (const Case c :
       {Case{hal::PixelFormat::y10, 1023}, Case{hal::PixelFormat::y12, 4095}, Case{hal::PixelFormat::y16, 65535}}) {
    Frame f(c.format, 4, 2, 10, words({0, c.full, (c.full + 1) / 2, c.full / 4}));
    cv::Mat scratch(2, 4, CV_8UC1);
    const cv::Mat g = to_grey8(f.view, scratch);
    EXPECT_EQ(g.at<std::uint8_t>(1, 0), 0);
    EXPECT_EQ(g.at<std::uint8_t>(1, 1), 255) << c.full;
    EXPECT_EQ(g.at<std::uint8_t>(1, 2), 128) << c.full;
    EXPECT_NEAR(g.at<std::uint8_t>(1, 3), 64, 1) << c.full;
  }
}

TEST(FrameConvert, YuyvIsReadByItsLumaSamples) {
  // Y0 U Y1 V: the grey image is Y0 Y1 Y2 Y3, whatever the chroma says.
  Frame f(hal::PixelFormat::yuyv, 4, 2, 8, {10, 200, 20, 50, 30, 0, 40, 255});
  cv::Mat scratch(2, 4, CV_8UC1);
  const cv::Mat g = to_grey8(f.view, scratch);
  EXPECT_EQ(g.at<std::uint8_t>(0, 0), 10);
  EXPECT_EQ(g.at<std::uint8_t>(0, 1), 20);
  EXPECT_EQ(g.at<std::uint8_t>(1, 2), 30);
  EXPECT_EQ(g.at<std::uint8_t>(1, 3), 40);
}

TEST(FrameConvert, RgbAndBgrAreReadByTheirLuma) {
  // BT.601 weights 77/150/29 of 256, rounded: red 77, green 149, blue 29, white 255.
  Frame rgb(hal::PixelFormat::rgb24, 4, 2, 12, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255});
  Frame bgr(hal::PixelFormat::bgr24, 4, 2, 12, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255});
  cv::Mat a(2, 4, CV_8UC1), b(2, 4, CV_8UC1);
  const cv::Mat ga = to_grey8(rgb.view, a), gb = to_grey8(bgr.view, b);
  EXPECT_EQ(ga.at<std::uint8_t>(0, 0), 77);
  EXPECT_EQ(ga.at<std::uint8_t>(0, 1), 149);
  EXPECT_EQ(ga.at<std::uint8_t>(0, 2), 29);
  EXPECT_EQ(ga.at<std::uint8_t>(0, 3), 255);
  EXPECT_EQ(gb.at<std::uint8_t>(0, 0), 29);  // the first byte is blue in BGR
  EXPECT_EQ(gb.at<std::uint8_t>(0, 2), 77);
}

TEST(FrameConvert, ColourFramesBecomeRgb) {
  cv::Mat out(2, 4, CV_8UC3);
  Frame bgr(hal::PixelFormat::bgr24, 4, 2, 12, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  ASSERT_TRUE(to_rgb8(bgr.view, out));
  EXPECT_EQ(out.at<cv::Vec3b>(1, 0), cv::Vec3b(3, 2, 1));
  EXPECT_EQ(out.at<cv::Vec3b>(1, 3), cv::Vec3b(12, 11, 10));
  // YUYV, full-range BT.601: neutral chroma keeps grey grey; V = 255 is red-shifted
  // by 1.402 * 127 = 178, U = 255 blue-shifted by 1.772 * 127 = 225.
  Frame yuv(hal::PixelFormat::yuyv, 4, 2, 8, {128, 128, 60, 128, 0, 255, 40, 128});
  ASSERT_TRUE(to_rgb8(yuv.view, out));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1), cv::Vec3b(60, 60, 60));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 225));  // Y 0, U 255: blue alone, clamped red and green
  EXPECT_EQ(out.at<cv::Vec3b>(0, 3)[2], 255);                // Y 40 + 225 clamps at 255
}

TEST(FrameConvert, GreyFormatsAreRefusedForTheClosedLoop) {
  for (auto f : {hal::PixelFormat::grey, hal::PixelFormat::y10, hal::PixelFormat::y12, hal::PixelFormat::y16}) {
    const Status s = rgb_format_supported(f, "devices/rgb");
    EXPECT_EQ(s.code(), ErrorCode::unsupported);
    EXPECT_NE(s.message().find("devices/rgb"), std::string_view::npos);
    EXPECT_NE(s.message().find("RGB3, BGR3 or YUYV"), std::string_view::npos);
    Frame frame(f, 4, 2, 8, {0, 0, 0, 0, 0, 0, 0, 0});
    cv::Mat out(2, 4, CV_8UC3);
    EXPECT_FALSE(to_rgb8(frame.view, out));
  }
  for (auto f : {hal::PixelFormat::rgb24, hal::PixelFormat::bgr24, hal::PixelFormat::yuyv})
    EXPECT_TRUE(rgb_format_supported(f, "rgb").is_ok());
}

}  // namespace
}  // namespace fabmark::pipeline
