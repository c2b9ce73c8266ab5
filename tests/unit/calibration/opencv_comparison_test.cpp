// SPDX-License-Identifier: MIT
// Calibration of OpenCV's sample stereo set against OpenCV 4.6's calibrateCamera
// and stereoCalibrate(CALIB_FIX_INTRINSIC) on the same images (square = 1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app/calibration/camera_calibration.hpp"
#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/stereo_calibration.hpp"
#include "app/image/image_io.hpp"
#include "opencv_reference.hpp"

namespace fabmark::calibration {
namespace {

using testing::reference_camera;
using testing::reference_stereo;
using testing::stereo_ids;
using testing::stereo_image;

constexpr BoardSize kBoard{9, 6};

// Detected once for every test in this file (detection has its own test).
const std::vector<BoardCorners>& detected(const std::string& side) {
  static std::map<std::string, std::vector<BoardCorners>> cache;
  auto& views = cache[side];
  if (views.empty()) {
    for (const auto& id : stereo_ids()) {
      const auto img = image::read_image(stereo_image(side, id));
      EXPECT_TRUE(img.is_ok());
      auto c = find_chessboard(*img, kBoard, {}, stereo_image(side, id));
      EXPECT_TRUE(c.is_ok()) << c.status().message();
      if (c) views.push_back(*c);
    }
  }
  return views;
}

const CameraCalibration& calibrated(const std::string& side) {
  static std::map<std::string, CameraCalibration> cache;
  if (!cache.count(side)) {
    auto c = calibrate_camera(detected(side), kBoard, 1.0, 640, 480);
    EXPECT_TRUE(c.is_ok()) << c.status().message();
    cache[side] = c ? *c : CameraCalibration{};
  }
  return cache[side];
}

double percent(double ours, double theirs) { return 100.0 * std::abs(ours - theirs) / std::abs(theirs); }

class OpenCvComparison : public ::testing::TestWithParam<std::string> {};

TEST_P(OpenCvComparison, IntrinsicsAndRmsMatchCalibrateCamera) {
  const std::string side = GetParam();
  ASSERT_EQ(detected(side).size(), 13u);
  const CameraCalibration& c = calibrated(side);
  const auto ref = reference_camera(side);
  const auto& cam = c.camera;
  std::printf(
      "%s: rms %.4f (OpenCV %.4f, %.2f%%)  fx %.3f (%.3f%%) fy %.3f (%.3f%%) cx %.3f (%.3f%%) cy %.3f (%.3f%%)\n",
      side.c_str(), c.rms, ref.rms, percent(c.rms, ref.rms), cam.fx, percent(cam.fx, ref.K(0, 0)), cam.fy,
      percent(cam.fy, ref.K(1, 1)), cam.cx, percent(cam.cx, ref.K(0, 2)), cam.cy, percent(cam.cy, ref.K(1, 2)));
  std::printf("%s: D %.4f %.4f %.5f %.5f %.4f (OpenCV %.4f %.4f %.5f %.5f %.4f), %d iterations\n", side.c_str(),
              cam.distortion.k1, cam.distortion.k2, cam.distortion.p1, cam.distortion.p2, cam.distortion.k3, ref.D(0),
              ref.D(1), ref.D(2), ref.D(3), ref.D(4), c.iterations);
  EXPECT_LT(percent(c.rms, ref.rms), 10.0);
  EXPECT_LT(percent(cam.fx, ref.K(0, 0)), 1.0);
  EXPECT_LT(percent(cam.fy, ref.K(1, 1)), 1.0);
  EXPECT_LT(percent(cam.cx, ref.K(0, 2)), 1.0);
  EXPECT_LT(percent(cam.cy, ref.K(1, 2)), 1.0);
  // The RMS is OpenCV's: sqrt(sum of squared residuals / number of corners).
  double sum = 0;
  int n = 0;
  for (const auto& v : c.views) {
    for (const auto& e : v.residuals) sum += e.squaredNorm();
    n += static_cast<int>(v.residuals.size());
  }
  EXPECT_NEAR(std::sqrt(sum / n), c.rms, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(BothCameras, OpenCvComparison, ::testing::Values("left", "right"));

std::vector<StereoView> stereo_views() {
  std::vector<StereoView> views;
  for (std::size_t k = 0; k < detected("left").size(); ++k)
    views.push_back({detected("left")[k], detected("right")[k]});
  return views;
}

void expect_matches_reference(const StereoCalibration& s, const char* what) {
  const auto ref = reference_stereo();
  const double baseline = s.pair.right_from_left.t.norm();
  const double angle_deg =
      s.pair.right_from_left.rotation_angle_to(geometry::RigidTransform{ref.R, ref.T}) * 180.0 / M_PI;
  std::printf(
      "stereo (%s): rms %.4f (OpenCV %.4f)  baseline %.4f squares (OpenCV %.4f, %.3f%%)  rotation differs by "
      "%.4f deg  T %.4f %.4f %.4f\n",
      what, s.rms, ref.rms, baseline, ref.baseline, percent(baseline, ref.baseline), angle_deg,
      s.pair.right_from_left.t.x(), s.pair.right_from_left.t.y(), s.pair.right_from_left.t.z());
  EXPECT_LT(percent(baseline, ref.baseline), 0.5);
  EXPECT_LT(angle_deg, 0.05);
}

TEST(StereoAgainstOpenCv, FixedIntrinsicsMatchStereoCalibrate) {
  const auto s = calibrate_stereo(calibrated("left").camera, calibrated("right").camera, stereo_views(), kBoard, 1.0,
                                  StereoIntrinsics::fixed);
  ASSERT_TRUE(s.is_ok()) << s.status().message();
  expect_matches_reference(*s, "fixed intrinsics");
  EXPECT_LT(percent(s->rms, reference_stereo().rms), 10.0);
  // Fixed means fixed.
  EXPECT_EQ(s->pair.left.fx, calibrated("left").camera.fx);
  EXPECT_EQ(s->pair.right.distortion.k1, calibrated("right").camera.distortion.k1);
}

TEST(StereoAgainstOpenCv, JointRefinementStaysCloseAndDoesNotRaiseTheError) {
  const auto fixed = calibrate_stereo(calibrated("left").camera, calibrated("right").camera, stereo_views(), kBoard,
                                      1.0, StereoIntrinsics::fixed);
  const auto joint = calibrate_stereo(calibrated("left").camera, calibrated("right").camera, stereo_views(), kBoard,
                                      1.0, StereoIntrinsics::refined);
  ASSERT_TRUE(fixed.is_ok() && joint.is_ok()) << joint.status().message();
  std::printf("stereo (joint): rms %.4f, fx left %.3f right %.3f\n", joint->rms, joint->pair.left.fx,
              joint->pair.right.fx);
  EXPECT_LE(joint->rms, fixed->rms + 1e-9);
  const double baseline = joint->pair.right_from_left.t.norm();
  EXPECT_LT(percent(baseline, reference_stereo().baseline), 2.0);
}

}  // namespace
}  // namespace fabmark::calibration
