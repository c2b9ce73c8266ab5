// SPDX-License-Identifier: MIT
// The pose's covariance against the spread of refined poses under image noise, and
// the trust check on markers nearly in a line.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "app/registration/pose_refinement.hpp"
#include "tests/unit/registration/scene.hpp"

namespace fabmark::registration {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Markers at `points` (model frame = IR-left frame shifted 500 mm ahead), each seen
// exactly by both cameras.
std::vector<MarkerObservation> observe(const geometry::StereoPair& pair, const geometry::RigidTransform& pose,
                                       const std::vector<Eigen::Vector3d>& points) {
  std::vector<MarkerObservation> obs;
  for (const auto& p : points) {
    const Eigen::Vector3d X = pose.apply(p);
    obs.push_back({p, *pair.left.project(X), *pair.right.project(pair.right_from_left.apply(X)), true, true});
  }
  return obs;
}

std::vector<Eigen::Vector3d> spread_points() {  // eight points on a 40 mm sphere, as markers on an object
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 8; ++i) {
    const double a = 2 * std::numbers::pi * i / 8, z = i % 2 ? -15.0 : 10.0;
    p.emplace_back(37 * std::cos(a), 37 * std::sin(a), z);
  }
  return p;
}

const geometry::RigidTransform kPose{geometry::rotation_from_axis_angle(Eigen::Vector3d(0.3, -0.2, 0.1)),
                                     Eigen::Vector3d(10, -5, 500)};

// The first-order covariance is the spread of the least-squares estimate under
// Gaussian pixel noise: 400 noisy refinements, compared on the largest eigenvalue
// of the sample covariance of the rotation error and of the centroid's error.
// 400 samples estimate a standard deviation to 1/sqrt(2*400) = 3.5 %; 15 % is four
// of those plus the linearisation (the noise moves the points 0.1 px on 1400 px).
TEST(PoseUncertainty, PredictsTheSpreadOfRefinedPosesUnderImageNoise) {
  const auto pair = test::paper_like_pair();
  const auto points = spread_points();
  const auto exact = observe(pair, kPose, points);
  const double sigma = 0.1;
  const PoseUncertainty u = pose_uncertainty(pair, exact, kPose, sigma, 40.0);
  ASSERT_FALSE(u.degenerate);
  EXPECT_DOUBLE_EQ(u.noise_px, sigma);  // exact pixels leave no residual: the floor is used
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::Matrix3d rot_cov = Eigen::Matrix3d::Zero(), pos_cov = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d centroid = observed_centroid(exact);
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    auto noisy = exact;
    for (auto& o : noisy) {
      o.px_left += Eigen::Vector2d(noise(rng), noise(rng));
      o.px_right += Eigen::Vector2d(noise(rng), noise(rng));
    }
    const RefinedPose r = refine_pose(pair, noisy, kPose);
    const Eigen::AngleAxisd d(r.pose.R * kPose.R.transpose());
    const Eigen::Vector3d w = d.angle() * d.axis();
    const Eigen::Vector3d e = r.pose.apply(centroid) - kPose.apply(centroid);
    rot_cov += w * w.transpose() / n;
    pos_cov += e * e.transpose() / n;
  }
  const double rot_sd_deg = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(rot_cov).eigenvalues()(2)) * kDeg;
  const double pos_sd_mm = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(pos_cov).eigenvalues()(2));
  std::printf("rotation: predicted %.4f deg, measured %.4f; centroid: predicted %.4f mm, measured %.4f\n",
              u.rotation_deg, rot_sd_deg, u.translation_mm, pos_sd_mm);
  EXPECT_NEAR(u.rotation_deg / rot_sd_deg, 1.0, 0.15);
  EXPECT_NEAR(u.translation_mm / pos_sd_mm, 1.0, 0.15);
  EXPECT_NEAR(u.displacement_mm, u.translation_mm + 40.0 * u.rotation_deg / kDeg, 1e-9);
  // Spread markers at 500 mm fix the pose far better than the 1 mm trust limit.
  EXPECT_LT(u.displacement_mm, 0.3);
}

// Three markers in a line leave the rotation about the line free; a little off the
// line, they fix it only weakly: the pose that rested on such markers in the
// independent scenes (1.9 degrees off with 0.045 px reprojection) is flagged.
TEST(PoseUncertainty, MarkersInALineDoNotFixThePose) {
  const auto pair = test::paper_like_pair();
  const std::vector<Eigen::Vector3d> line{{-30, 0, 0}, {0, 0, 0}, {30, 0, 0}};
  const PoseUncertainty in_line = pose_uncertainty(pair, observe(pair, kPose, line), kPose, 0.1, 50.0);
  EXPECT_TRUE(in_line.degenerate);
  EXPECT_TRUE(std::isinf(in_line.displacement_mm));
  // 0.5 mm off the line over 60 mm: the rotation about it is fixed by 0.5 mm of
  // lever, so its sigma is about that of a point (~0.1 mm lateral, 0.3 mm in
  // depth at 500 mm) over 0.5 mm: tens of degrees.
  const std::vector<Eigen::Vector3d> nearly{{-30, 0, 0}, {0, 0.5, 0}, {30, 0, 0}};
  const PoseUncertainty weak = pose_uncertainty(pair, observe(pair, kPose, nearly), kPose, 0.1, 50.0);
  EXPECT_FALSE(weak.degenerate);
  EXPECT_GT(weak.rotation_deg, 2.0);
  EXPECT_GT(weak.displacement_mm, 1.0);
  // The same three markers as a triangle of 30 mm height are trusted.
  const std::vector<Eigen::Vector3d> triangle{{-30, 0, 0}, {0, 30, 0}, {30, 0, 0}};
  const PoseUncertainty good = pose_uncertainty(pair, observe(pair, kPose, triangle), kPose, 0.1, 50.0);
  EXPECT_LT(good.displacement_mm, 1.0);
}

}  // namespace
}  // namespace fabmark::registration
