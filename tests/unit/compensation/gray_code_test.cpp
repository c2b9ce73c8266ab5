// SPDX-License-Identifier: MIT
// Gray code: patterns, decoding through the virtual rig's RGB capture (blur, noise,
// quantisation), the inverse map, and the map file.
#include "app/compensation/gray_code.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>

#include "app/compensation/calibration_files.hpp"
#include "app/sim/rgb_capture.hpp"
#include "platform/atomic_file.hpp"
#include "synthetic_rig.hpp"

namespace fabmark::compensation {
namespace {

TEST(GrayCode, LayoutAndPatternBits) {
  const auto layout = GrayCodeLayout::for_projector(1280, 800);
  EXPECT_EQ(layout.column_bits, 11);
  EXPECT_EQ(layout.row_bits, 10);
  EXPECT_EQ(layout.pattern_count(), 42);
  cv::Mat on, off;
  ASSERT_TRUE(render_gray_code_pattern(layout, 20, on).is_ok());  // column bit 10: the least significant
  ASSERT_TRUE(render_gray_code_pattern(layout, 21, off).is_ok());
  // Gray LSB of x is bit 0 of x ^ (x >> 1): 0 1 1 0 0 1 1 0 ...
  const int expected[] = {0, 255, 255, 0, 0, 255, 255, 0};
  for (int x = 0; x < 8; ++x) {
    EXPECT_EQ(on.at<std::uint8_t>(5, x), expected[x]) << x;
    EXPECT_EQ(off.at<std::uint8_t>(5, x), 255 - expected[x]) << x;
  }
  EXPECT_FALSE(render_gray_code_pattern(layout, 42, on).is_ok());
}

class GrayCodeRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new rig::VirtualWorld(testing::synthetic_rig());
    // A plane at 800 mm with dark marker-like disks: decoding must not depend on albedo.
    const auto surface = testing::plane(*rig_, 800, [](float x, float y) {
      const float fx = std::fmod(std::fabs(x), 40.f) - 20.f, fy = std::fmod(std::fabs(y), 40.f) - 20.f;
      return fx * fx + fy * fy < 36.f ? 0.3f : 0.9f;
    });
    auto capture = sim::RgbCapture::create(*rig_, 7);
    ASSERT_TRUE(capture.is_ok());
    const auto layout = GrayCodeLayout::for_projector(rig_->projector.width, rig_->projector.height);
    std::vector<cv::Mat> captures(static_cast<std::size_t>(layout.pattern_count()));
    cv::Mat pattern, rgb;
    for (int i = 0; i < layout.pattern_count(); ++i) {
      ASSERT_TRUE(render_gray_code_pattern(layout, i, pattern).is_ok());
      cv::cvtColor(pattern, rgb, cv::COLOR_GRAY2RGB);
      auto& out = captures[static_cast<std::size_t>(i)];
      out.create(rig_->rgb.height, rig_->rgb.width, CV_8UC3);
      sim::RgbCaptureStats stats;
      ASSERT_TRUE(capture->capture(surface, Eigen::Vector3f::Ones(), rgb, out, stats).is_ok());
    }
    auto decoded = decode_gray_code(layout, captures, GrayCodeDecodeOptions{});
    ASSERT_TRUE(decoded.is_ok()) << decoded.status().c_str();
    decoded_ = new PixelMap(std::move(*decoded));
  }
  static void TearDownTestSuite() {
    delete rig_;
    delete decoded_;
  }
  static rig::VirtualWorld* rig_;
  static PixelMap* decoded_;
};
rig::VirtualWorld* GrayCodeRig::rig_ = nullptr;
PixelMap* GrayCodeRig::decoded_ = nullptr;

TEST_F(GrayCodeRig, DecodesTheRigsProjectorMapExactlyWhereValid) {
  const PixelMap truth = testing::geometric_map(*rig_);
  std::size_t lit = 0, valid = 0, exact = 0;
  for (std::size_t i = 0; i < truth.projector_of_camera.size(); ++i) {
    if (truth.projector_of_camera[i] < 0) continue;
    ++lit;
    if (decoded_->projector_of_camera[i] < 0) continue;
    ++valid;
    exact += decoded_->projector_of_camera[i] == truth.projector_of_camera[i] ? 1 : 0;
  }
  std::printf("gray code: %zu lit camera pixels, %zu valid (%.1f%%), %zu exact\n", lit, valid, 100.0 * valid / lit,
              exact);
  EXPECT_EQ(exact, valid);
  EXPECT_GT(static_cast<double>(valid) / static_cast<double>(lit), 0.60);
}

TEST_F(GrayCodeRig, InverseMapLandsOnTheProjectorPixel) {
  const PixelMap truth = testing::geometric_map(*rig_);
  std::size_t mapped = 0, within_one = 0, total = 0;
  double worst = 0;
  for (int y = 20; y < rig_->projector.height - 20; ++y) {
    for (int x = 20; x < rig_->projector.width - 20; ++x) {
      const auto j = static_cast<std::size_t>(y * rig_->projector.width + x);
      if (truth.camera_of_projector[j] < 0) continue;
      ++total;
      const std::int32_t c = decoded_->camera_of_projector[j];
      if (c < 0) continue;
      ++mapped;
      // The camera pixel must see (within one camera pixel) where projector pixel j lands.
      const auto p = rig_->projector.ray(Eigen::Vector2d(x, y));
      const auto q = rig_->rgb.project(*p);
      const double dx = q->x() - c % rig_->rgb.width, dy = q->y() - c / rig_->rgb.width;
      within_one += dx * dx + dy * dy <= 1.0 ? 1 : 0;
      worst = std::max(worst, std::sqrt(dx * dx + dy * dy));
    }
  }
  std::printf("inverse map: %zu of %zu projector pixels mapped, %zu within 1 px, worst %.2f px\n", mapped, total,
              within_one, worst);
  // Camera pixels on a stripe edge of any of the 21 bits are invalid (about 40 %),
  // so some projector pixels are filled from their neighbours' slope-corrected positions.
  EXPECT_GT(static_cast<double>(mapped) / static_cast<double>(total), 0.99);
  EXPECT_GT(static_cast<double>(within_one) / static_cast<double>(mapped), 0.995);
  EXPECT_LT(worst, 2.0);
}

TEST_F(GrayCodeRig, MapFileRoundTripsAndRejectsDamage) {
  const std::string path = ::testing::TempDir() + "/fabmark_pixel_map.bin";
  ASSERT_TRUE(write_pixel_map(path, *decoded_).is_ok());
  auto back = read_pixel_map(path);
  ASSERT_TRUE(back.is_ok()) << back.status().c_str();
  EXPECT_EQ(back->projector_of_camera, decoded_->projector_of_camera);
  EXPECT_EQ(back->camera_of_projector, decoded_->camera_of_projector);

  auto bytes = read_file(path);
  ASSERT_TRUE(bytes.is_ok());
  const std::string truncated = bytes->substr(0, bytes->size() - 4);
  ASSERT_TRUE(write_file_atomic(path, std::string_view(truncated)).is_ok());
  auto bad = read_pixel_map(path);
  ASSERT_FALSE(bad.is_ok());
  EXPECT_NE(bad.status().message().find("ends early"), std::string_view::npos) << bad.status().c_str();

  std::string corrupt = *bytes;
  const std::int32_t wild = 1 << 30;  // first camera entry out of range
  std::memcpy(corrupt.data() + 32, &wild, sizeof wild);
  ASSERT_TRUE(write_file_atomic(path, std::string_view(corrupt)).is_ok());
  EXPECT_FALSE(read_pixel_map(path).is_ok());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace fabmark::compensation

namespace fabmark::compensation {
namespace {

// A camera image sent through camera_of_projector: each projector pixel holds the
// bytes of its own camera pixel, black where it has none; a camera image of the
// wrong size is refused.
TEST(CameraToProjector, EachProjectorPixelTakesItsCameraPixel) {
  PixelMap map;
  map.camera_width = 4;
  map.camera_height = 3;
  map.projector_width = 3;
  map.projector_height = 2;
  map.camera_of_projector = {11, 0, -1, 5, 5, 7};
  cv::Mat camera(3, 4, CV_8UC3);
  for (int i = 0; i < 12; ++i)
    camera.at<cv::Vec3b>(i / 4, i % 4) =
        cv::Vec3b(static_cast<std::uint8_t>(10 * i), static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(200 - i));
  auto projector = camera_to_projector(camera, map);
  ASSERT_TRUE(projector.is_ok()) << projector.status().c_str();
  ASSERT_EQ(projector->size(), cv::Size(3, 2));
  const int expected[6] = {11, 0, -1, 5, 5, 7};
  for (int j = 0; j < 6; ++j) {
    const cv::Vec3b got = projector->at<cv::Vec3b>(j / 3, j % 3);
    const int c = expected[j];
    const cv::Vec3b want = c < 0 ? cv::Vec3b(0, 0, 0) : camera.at<cv::Vec3b>(c / 4, c % 4);
    EXPECT_EQ(got, want) << "projector pixel " << j;
  }
  const cv::Mat wrong(4, 4, CV_8UC3, cv::Scalar::all(1));
  const auto refused = camera_to_projector(wrong, map);
  ASSERT_FALSE(refused.is_ok());
  EXPECT_NE(std::string(refused.status().c_str()).find("4x3"), std::string::npos) << refused.status().c_str();
}

}  // namespace
}  // namespace fabmark::compensation
