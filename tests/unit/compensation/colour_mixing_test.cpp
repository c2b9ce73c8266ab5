// SPDX-License-Identifier: MIT
// V and E from five uniform projections on a white plane through the virtual rig's
// RGB capture, against the values the capture model implies per pixel.
#include "app/compensation/colour_mixing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "app/compensation/calibration_files.hpp"
#include "app/sim/rgb_capture.hpp"
#include "synthetic_rig.hpp"

namespace fabmark::compensation {
namespace {

std::vector<cv::Mat> capture_five(const rig::VirtualWorld& rig, const render::SurfaceBuffer& white, bool noise) {
  auto capture = sim::RgbCapture::create(rig, 11);
  capture->set_noise(noise);
  std::vector<cv::Mat> out;
  for (int k = 0; k < kCalibrationColours; ++k) {
    const auto p = calibration_projection(static_cast<CalibrationColour>(k));
    cv::Mat frame(rig.projector.height, rig.projector.width, CV_8UC3, cv::Scalar(p[0], p[1], p[2]));
    cv::Mat img(rig.rgb.height, rig.rgb.width, CV_8UC3);
    sim::RgbCaptureStats stats;
    EXPECT_TRUE(capture->capture(white, Eigen::Vector3f::Ones(), frame, img, stats).is_ok());
    out.push_back(img);
  }
  return out;
}

TEST(ColourMixing, RecoversVAndEWithinNoise) {
  const auto rig = testing::synthetic_rig();
  const auto white = testing::plane(rig, 1000, [](float, float) { return 1.f; });
  const auto captures = capture_five(rig, white, true);
  auto mixing = calibrate_colour_mixing(captures, rig.rgb, 1000, ColourMixingOptions{});
  ASSERT_TRUE(mixing.is_ok()) << mixing.status().c_str();

  const Eigen::Matrix3f V = rig.radiometry.V.cast<float>();
  const Eigen::Vector3f E = rig.radiometry.E.cast<float>();
  double sum_v = 0, sum_e = 0, max_v = 0;
  std::size_t n = 0, lit = 0;
  for (int y = 0; y < rig.rgb.height; ++y) {
    for (int x = 0; x < rig.rgb.width; ++x) {
      const auto i = static_cast<std::size_t>(y * rig.rgb.width + x);
      const auto p = rig.projector.project(*rig.rgb.ray(Eigen::Vector2d(x, y)));
      if (!rig.projector.contains(*p, 4)) continue;  // inside the projector, away from its edge blur
      ++lit;
      if (mixing->valid[i] == 0) continue;
      ++n;
      // The model's V at this pixel: (d / d(t))^2 cos(theta) = cos^3 on a plane facing the rig.
      const float c = white.cos_incidence[i];
      const Eigen::Matrix3f expected = V * (c * c * c);
      const double ev = (mixing->V[i] - expected).cwiseAbs().mean();
      sum_v += ev;
      max_v = std::max(max_v, (mixing->V[i] - expected).cwiseAbs().maxCoeff() * 1.0);
      sum_e += (mixing->E[i] - E).cwiseAbs().mean();
      EXPECT_NEAR(mixing->distance_mm[i], white.distance[i], 1e-2);
    }
  }
  std::printf("colour mixing: %zu of %zu lit pixels valid; mean |dV| %.5f, max |dV| %.4f, mean |dE| %.5f\n", n, lit,
              sum_v / n, max_v, sum_e / n);
  EXPECT_EQ(n, lit);
  EXPECT_LT(sum_v / n, 0.003);  // one 8-bit level is 0.0039
  EXPECT_LT(max_v, 0.03);
  EXPECT_LT(sum_e / n, 0.002);
}

TEST(ColourMixing, RejectsSaturatedPixelsAndRoundTripsTheFile) {
  auto rig = testing::synthetic_rig();
  const auto white = testing::plane(rig, 1000, [](float, float) { return 1.f; });
  rig.radiometry.V *= 2.2;  // white now clips in the camera
  const auto captures = capture_five(rig, white, false);
  auto mixing = calibrate_colour_mixing(captures, rig.rgb, 1000, ColourMixingOptions{});
  ASSERT_TRUE(mixing.is_ok());
  const auto centre = static_cast<std::size_t>(480 * rig.rgb.width + 640);
  EXPECT_EQ(mixing->valid[centre], 0);

  const std::string path = ::testing::TempDir() + "/fabmark_colour_mixing.bin";
  ASSERT_TRUE(write_colour_mixing(path, *mixing).is_ok());
  auto back = read_colour_mixing(path);
  ASSERT_TRUE(back.is_ok()) << back.status().c_str();
  EXPECT_EQ(back->plane_distance_mm, 1000);
  EXPECT_EQ(back->valid, mixing->valid);
  const auto some = static_cast<std::size_t>(100 * rig.rgb.width + 50);
  EXPECT_EQ(back->V[some], mixing->V[some]);
  EXPECT_EQ(back->E[some], mixing->E[some]);
  EXPECT_FALSE(read_colour_mixing(path + ".missing").is_ok());
  std::remove(path.c_str());
}

TEST(ColourMixing, RefusesWrongInput) {
  const auto rig = testing::synthetic_rig();
  std::vector<cv::Mat> four(4, cv::Mat(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar::all(0)));
  EXPECT_FALSE(calibrate_colour_mixing(four, rig.rgb, 1000, ColourMixingOptions{}).is_ok());
}

}  // namespace
}  // namespace fabmark::compensation
