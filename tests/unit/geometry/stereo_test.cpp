// SPDX-License-Identifier: MIT
#include "app/geometry/stereo.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fabmark::geometry {
namespace {

StereoPair converging_pair() {
  StereoPair p;
  p.left.fx = p.left.fy = 1600;
  p.left.cx = 640;
  p.left.cy = 480;
  p.left.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0};
  p.right = p.left;
  p.right.cx = 636;
  // 200 mm baseline, each camera toed in towards a point 500 mm ahead.
  const double toe = std::atan2(100.0, 500.0);
  p.right_from_left.R = rotation_from_axis_angle(Eigen::Vector3d(0, -2 * toe, 0));
  p.right_from_left.t = p.right_from_left.R * Eigen::Vector3d(-200, 0, 0);
  return p;
}

TEST(Triangulation, ExactObservationsGiveTheTruePoint) {
  const StereoPair pair = converging_pair();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-60, 60);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d x(100 + u(rng), u(rng), 500 + u(rng));
    const auto pl = pair.left.project(x);
    const auto pr = pair.right.project(pair.right_from_left.apply(x));
    ASSERT_TRUE(pl && pr);
    const auto t = triangulate(pair, *pl, *pr);
    ASSERT_TRUE(t.is_ok()) << t.status().message();
    EXPECT_LT((t->point_left - x).norm(), 1e-6);
    EXPECT_LT(t->reprojection_px, 1e-6);
  }
}

TEST(Triangulation, NoisyObservationsStayWithinTheStereoErrorBound) {
  const StereoPair pair = converging_pair();
  std::mt19937 rng(10);
  std::normal_distribution<double> noise(0, 0.2);  // 0.2 px
  double sum_sq = 0;
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d x(100, 0, 500);
    const auto pl = pair.left.project(x);
    const auto pr = pair.right.project(pair.right_from_left.apply(x));
    const auto t =
        triangulate(pair, *pl + Eigen::Vector2d(noise(rng), noise(rng)), *pr + Eigen::Vector2d(noise(rng), noise(rng)));
    ASSERT_TRUE(t.is_ok());
    sum_sq += (t->point_left - x).squaredNorm();
    // Refinement never makes the fit worse than the noise itself allows.
    EXPECT_LT(t->reprojection_px, 1.0);
  }
  // Depth error ~ z^2 sigma / (f b) = 500^2 * 0.2 / (1600 * 200) = 0.16 mm; lateral far less.
  EXPECT_LT(std::sqrt(sum_sq / n), 0.3);
}

TEST(Triangulation, EpipolarDistanceIsZeroForTrueMatchesAndLargeForWrongOnes) {
  const StereoPair pair = converging_pair();
  const Eigen::Vector3d x(80, 20, 520);
  const Eigen::Vector3d xr = pair.right_from_left.apply(x);
  const Eigen::Vector2d nl(x.x() / x.z(), x.y() / x.z()), nr(xr.x() / xr.z(), xr.y() / xr.z());
  EXPECT_LT(epipolar_distance_px(pair, nl, nr), 1e-9);
  EXPECT_GT(epipolar_distance_px(pair, nl, nr + Eigen::Vector2d(0, 10.0 / 1600)), 9.0);
}

}  // namespace
}  // namespace fabmark::geometry
