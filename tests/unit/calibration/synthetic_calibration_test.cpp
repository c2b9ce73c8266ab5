// SPDX-License-Identifier: MIT
// Calibration where the truth is known exactly: chessboards rendered through a
// known distorted camera (board_renderer.hpp), detected and calibrated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "app/calibration/camera_calibration.hpp"
#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/stereo_calibration.hpp"
#include "board_renderer.hpp"
#include "synthetic_rig.hpp"

namespace fabmark::calibration {
namespace {

using testing::kSyntheticBoard;
using testing::kSyntheticSquare;
using testing::synthetic_camera;
using testing::synthetic_poses;

const testing::BoardRenderer& renderer() { return testing::synthetic_renderer(); }

double percent(double ours, double truth) { return 100.0 * std::abs(ours - truth) / std::abs(truth); }

TEST(SyntheticCalibration, DetectsEveryViewInTrueOrderAndRecoversIntrinsics) {
  std::vector<BoardCorners> views, truths;
  double sum = 0;
  int n = 0;
  for (const auto& pose : synthetic_poses()) {
    const cv::Mat img = renderer().render(pose);
    const auto truth = renderer().corners(pose);
    auto c = find_chessboard(img, kSyntheticBoard, {}, "synthetic view");
    ASSERT_TRUE(c.is_ok()) << c.status().message();
    double view_sum = 0;
    for (std::size_t k = 0; k < truth.size(); ++k) view_sum += ((*c)[k] - truth[k]).norm();
    // Order included: a 180-degree turn of the board must not flip the corners.
    EXPECT_LT(view_sum / truth.size(), 0.1) << "view " << views.size();
    sum += view_sum;
    n += static_cast<int>(truth.size());
    views.push_back(*c);
    truths.push_back(truth);
  }
  const auto cal = calibrate_camera(views, kSyntheticBoard, kSyntheticSquare, 640, 480);
  ASSERT_TRUE(cal.is_ok()) << cal.status().message();
  const auto& t = synthetic_camera();
  const auto& c = cal->camera;
  std::printf(
      "synthetic: corner error %.4f px mean; rms %.4f; fx %.3f%% fy %.3f%% cx %.3f%% cy %.3f%%; k1 %.4f (%.4f)\n",
      sum / n, cal->rms, percent(c.fx, t.fx), percent(c.fy, t.fy), percent(c.cx, t.cx), percent(c.cy, t.cy),
      c.distortion.k1, t.distortion.k1);
  EXPECT_LT(percent(c.fx, t.fx), 0.2);
  EXPECT_LT(percent(c.fy, t.fy), 0.2);
  EXPECT_LT(percent(c.cx, t.cx), 0.2);
  EXPECT_LT(percent(c.cy, t.cy), 0.2);
  EXPECT_LT(cal->rms, 0.1);
  // The lens is recovered too: compare the whole camera map where the boards
  // were seen, rather than coefficients (k2 and k3 trade off).
  double worst = 0;
  for (const auto& truth : truths) {
    for (const auto& px : truth) {
      const auto n_true = t.pixel_to_normalized(px);
      ASSERT_TRUE(n_true);
      worst = std::max(worst, (c.normalized_to_pixel(*n_true) - px).norm());
    }
  }
  std::printf("synthetic: camera map differs from the truth by at most %.3f px where boards were seen\n", worst);
  EXPECT_LT(worst, 0.3);
}

TEST(SyntheticCalibration, DetectsThroughBlurNoiseAndUnevenLight) {
  // Defocus blur (sigma 1.5 px), light falling from 100% to 35% across the
  // image, and 4 grey levels of noise, on the strongly tilted views.
  std::mt19937 rng(11);
  double sum = 0;
  int n = 0;
  for (const std::size_t k : {1u, 3u, 5u, 8u}) {
    const geometry::RigidTransform pose = synthetic_poses()[k];
    cv::Mat img;
    renderer().render(pose).convertTo(img, CV_32F);
    cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
    cv::Mat noise(img.size(), CV_32F);
    cv::randn(noise, 0, 4);
    for (int v = 0; v < img.rows; ++v) {
      for (int u = 0; u < img.cols; ++u) {
        img.at<float>(v, u) =
            img.at<float>(v, u) * static_cast<float>(1.0 - 0.65 * u / img.cols) + noise.at<float>(v, u);
      }
    }
    cv::Mat grey;
    img.convertTo(grey, CV_8U);
    const auto c = find_chessboard(grey, kSyntheticBoard, {}, "degraded view");
    ASSERT_TRUE(c.is_ok()) << "view " << k << ": " << c.status().message();
    const auto truth = renderer().corners(pose);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      ASSERT_TRUE((*c)[i].allFinite() && truth[i].allFinite())
          << "view " << k << " corner " << i << " " << (*c)[i].transpose() << " / " << truth[i].transpose();
      sum += ((*c)[i] - truth[i]).norm();
    }
    n += static_cast<int>(truth.size());
  }
  std::printf("degraded synthetic views: corner error %.4f px mean\n", sum / n);
  EXPECT_LT(sum / n, 0.15);
}

TEST(SyntheticCalibration, StereoRecoversAKnownRelativePose) {
  // A second camera 80 mm to the right, toed in by 5 degrees: exact corners
  // plus 0.05 px noise, so this checks the estimator, not the detector.
  const geometry::PinholeCamera left = synthetic_camera();
  geometry::PinholeCamera right = left;
  right.fx = 600;
  right.fy = 602;
  right.cx = 325;
  right.distortion = {-0.15, 0.03, 0.0, 0.001, 0.0};
  const geometry::RigidTransform truth{geometry::rotation_from_axis_angle(Eigen::Vector3d(0.01, -5 * M_PI / 180, 0.02)),
                                       Eigen::Vector3d(-80, 1.5, 2.0)};
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.05);
  std::vector<StereoView> views;
  const auto pts = board_points(kSyntheticBoard, kSyntheticSquare);
  for (const auto& pose : synthetic_poses()) {
    StereoView v;
    for (const auto& p : pts) {
      const Eigen::Vector3d x = pose.apply(p);
      v.first.push_back(*left.project(x) + Eigen::Vector2d(noise(rng), noise(rng)));
      v.second.push_back(*right.project(truth.apply(x)) + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    views.push_back(v);
  }
  for (const auto mode : {StereoIntrinsics::fixed, StereoIntrinsics::refined}) {
    const auto s = calibrate_stereo(left, right, views, kSyntheticBoard, kSyntheticSquare, mode);
    ASSERT_TRUE(s.is_ok()) << s.status().message();
    const double angle = s->pair.right_from_left.rotation_angle_to(truth) * 180 / M_PI;
    const double dt = (s->pair.right_from_left.t - truth.t).norm();
    std::printf("synthetic stereo (%s): rotation error %.5f deg, translation error %.4f mm, rms %.4f\n",
                mode == StereoIntrinsics::fixed ? "fixed" : "joint", angle, dt, s->rms);
    // Joint refinement lets the principal points trade with the rotation.
    const double angle_bound_deg = mode == StereoIntrinsics::fixed ? 0.01 : 0.2;
    EXPECT_LT(angle, angle_bound_deg);
    // The views fix the right camera's centre c; t = -R c, so a rotation error of
    // d radians moves t by |c| d = |t| d beside the 0.1 mm the noise leaves with
    // the intrinsics fixed. (From the same views the joint estimate lands 0.18 mm
    // off on arm64 and 0.05 mm on x86-64, where rounding differs: both within this.)
    EXPECT_LT(dt, 0.1 + truth.t.norm() * angle_bound_deg * M_PI / 180);
    // Per-point RMS of 2-D noise with 0.05 px per axis: 0.05 sqrt(2).
    EXPECT_NEAR(s->rms, 0.05 * std::sqrt(2.0), 0.005);
  }
}

TEST(SyntheticCalibration, FrontoParallelViewsAreRejectedAsDegenerate) {
  // Parallel board planes (Zhang 2000, sec. 3.3: no new constraint on K),
  // however the board is moved or turned within the plane.
  std::vector<BoardCorners> views;
  const auto pts = board_points(kSyntheticBoard, kSyntheticSquare);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.1);
  int k = 0;
  for (const auto& centre : {Eigen::Vector3d(0, 0, 500), Eigen::Vector3d(-60, 30, 420), Eigen::Vector3d(50, -40, 600),
                             Eigen::Vector3d(20, 50, 380), Eigen::Vector3d(-30, -20, 700)}) {
    const auto pose = testing::board_pose(kSyntheticBoard, kSyntheticSquare, centre, 0, 0, 0.4 * k++);
    BoardCorners v;
    for (const auto& p : pts) {
      v.push_back(*synthetic_camera().project(pose.apply(p)) + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    views.push_back(v);
  }
  const auto cal = calibrate_camera(views, kSyntheticBoard, kSyntheticSquare, 640, 480);
  ASSERT_FALSE(cal.is_ok());
  EXPECT_NE(cal.status().message().find("parallel"), std::string::npos) << cal.status().message();
}

TEST(SyntheticCalibration, FewerThanThreeViewsAreRejected) {
  const auto pts = board_points(kSyntheticBoard, kSyntheticSquare);
  std::vector<BoardCorners> views;
  for (int k = 0; k < 2; ++k) {
    BoardCorners v;
    for (const auto& p : pts) v.push_back(*synthetic_camera().project(synthetic_poses()[k].apply(p)));
    views.push_back(v);
  }
  const auto cal = calibrate_camera(views, kSyntheticBoard, kSyntheticSquare, 640, 480);
  ASSERT_FALSE(cal.is_ok());
  EXPECT_NE(cal.status().message().find("at least 3"), std::string::npos) << cal.status().message();
}

}  // namespace
}  // namespace fabmark::calibration
