// SPDX-License-Identifier: MIT
// The estimators on exact data: homography, Zhang's closed form and the
// Levenberg-Marquardt bundle recover the truth to numerical precision.
#include <gtest/gtest.h>

#include "app/calibration/bundle.hpp"
#include "app/calibration/homography.hpp"
#include "app/calibration/zhang_init.hpp"
#include "synthetic_rig.hpp"

namespace fabmark::calibration {
namespace {

using testing::kSyntheticBoard;
using testing::kSyntheticSquare;
using testing::synthetic_poses;

geometry::PinholeCamera pinhole() {
  geometry::PinholeCamera c = testing::synthetic_camera();
  c.distortion = {};
  return c;
}

std::vector<Eigen::Vector2d> project(const geometry::PinholeCamera& cam, const geometry::RigidTransform& pose) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : board_points(kSyntheticBoard, kSyntheticSquare)) out.push_back(*cam.project(pose.apply(p)));
  return out;
}

std::vector<Eigen::Vector2d> planar_points() {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : board_points(kSyntheticBoard, kSyntheticSquare)) out.emplace_back(p.x(), p.y());
  return out;
}

TEST(Homography, ExactPointsGiveTheExactMapping) {
  const auto cam = pinhole();
  const auto pose = synthetic_poses()[2];
  const auto src = planar_points();
  const auto dst = project(cam, pose);
  const auto h = fit_homography(src, dst);
  ASSERT_TRUE(h.is_ok()) << h.status().message();
  for (std::size_t k = 0; k < src.size(); ++k) {
    const Eigen::Vector3d q = *h * src[k].homogeneous();
    EXPECT_LT((q.hnormalized() - dst[k]).norm(), 1e-8);
  }
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}};
  EXPECT_FALSE(fit_homography(line, line).is_ok());
}

TEST(ZhangClosedForm, ExactHomographiesGiveTheExactIntrinsicsAndPoses) {
  const auto cam = pinhole();
  std::vector<Eigen::Matrix3d> hs;
  for (const auto& pose : synthetic_poses()) hs.push_back(*fit_homography(planar_points(), project(cam, pose)));
  const auto k = closed_form_intrinsics(hs, cam.width, cam.height);
  ASSERT_TRUE(k.is_ok()) << k.status().message();
  EXPECT_NEAR(k->fx, cam.fx, 1e-6 * cam.fx);
  EXPECT_NEAR(k->fy, cam.fy, 1e-6 * cam.fy);
  EXPECT_NEAR(k->cx, cam.cx, 1e-6 * cam.fx);
  EXPECT_NEAR(k->cy, cam.cy, 1e-6 * cam.fy);
  for (std::size_t v = 0; v < hs.size(); ++v) {
    const auto pose = pose_from_homography(k->K(), hs[v]);
    EXPECT_LT(pose.rotation_angle_to(synthetic_poses()[v]), 1e-7);
    EXPECT_LT((pose.t - synthetic_poses()[v].t).norm(), 1e-5);
  }
}

TEST(Bundle, ConvergesToTheTruthFromAPerturbedStart) {
  const auto truth = testing::synthetic_camera();  // with distortion
  BundleProblem problem;
  geometry::PinholeCamera start = truth;
  start.fx *= 1.03;
  start.fy *= 0.98;
  start.cx += 6;
  start.cy -= 4;
  start.distortion = {};
  problem.cameras = {start};
  problem.camera_fixed = {false};
  const auto pts = board_points(kSyntheticBoard, kSyntheticSquare);
  for (std::size_t v = 0; v < synthetic_poses().size(); ++v) {
    const auto pose = synthetic_poses()[v];
    geometry::RigidTransform off = pose;
    off.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.02, -0.03, 0.01)) * off.R;
    off.t += Eigen::Vector3d(3, -2, 10);
    problem.poses.push_back(off);
    for (const auto& p : pts) {
      problem.observations.push_back({0, static_cast<int>(v), -1, p, *truth.project(pose.apply(p))});
    }
  }
  const auto report = refine_bundle(problem, {});
  ASSERT_TRUE(report.is_ok()) << report.status().message();
  EXPECT_GT(report->initial_rms, 1.0);
  EXPECT_LT(report->final_rms, 1e-6);
  const auto& c = problem.cameras[0];
  EXPECT_NEAR(c.fx, truth.fx, 1e-5);
  EXPECT_NEAR(c.cy, truth.cy, 1e-5);
  EXPECT_NEAR(c.distortion.k1, truth.distortion.k1, 1e-6);
  EXPECT_NEAR(c.distortion.p2, truth.distortion.p2, 1e-7);
}

}  // namespace
}  // namespace fabmark::calibration
