// SPDX-License-Identifier: MIT
#include "app/geometry/camera_model.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fabmark::geometry {
namespace {

PinholeCamera typical_camera() {
  PinholeCamera c;
  c.fx = 1400;
  c.fy = 1402;
  c.cx = 641.3;
  c.cy = 478.9;
  // A moderately strong lens, like an 8 mm C-mount on a 1/3" sensor.
  c.distortion = {-0.21, 0.09, 0.0012, -0.0008, -0.015};
  return c;
}

TEST(CameraModel, UndistortInvertsDistortToOneMicroPixelOverTheImage) {
  const PinholeCamera c = typical_camera();
  double worst = 0;
  for (int y = 0; y < c.height; y += 20) {
    for (int x = 0; x < c.width; x += 20) {
      const Eigen::Vector2d px(x, y);
      const auto xn = c.pixel_to_normalized(px);
      ASSERT_TRUE(xn.has_value()) << x << "," << y;
      worst = std::max(worst, (c.normalized_to_pixel(*xn) - px).norm());
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(CameraModel, DistortionMatchesOpenCvFormula) {
  // Hand-evaluated OpenCV model at one point (x, y) = (0.3, -0.2).
  PinholeCamera c;
  c.distortion = {0.1, 0.01, 0.001, 0.002, 0.0001};
  const double x = 0.3, y = -0.2, r2 = x * x + y * y;
  const double radial = 1 + 0.1 * r2 + 0.01 * r2 * r2 + 0.0001 * r2 * r2 * r2;
  const double xd = x * radial + 2 * 0.001 * x * y + 0.002 * (r2 + 2 * x * x);
  const double yd = y * radial + 0.001 * (r2 + 2 * y * y) + 2 * 0.002 * x * y;
  const Eigen::Vector2d d = c.distort({x, y});
  EXPECT_NEAR(d.x(), xd, 1e-15);
  EXPECT_NEAR(d.y(), yd, 1e-15);
}

TEST(CameraModel, JacobianMatchesFiniteDifferences) {
  const PinholeCamera c = typical_camera();
  const Eigen::Vector2d x0(0.25, -0.31);
  const Eigen::Matrix2d j = c.distort_jacobian(x0);
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d dx = Eigen::Vector2d::Zero();
    dx(k) = h;
    const Eigen::Vector2d num = (c.distort(x0 + dx) - c.distort(x0 - dx)) / (2 * h);
    EXPECT_NEAR((j.col(k) - num).norm(), 0, 1e-7);
  }
}

TEST(CameraModel, ProjectAndRayAgree) {
  const PinholeCamera c = typical_camera();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-150, 150), z(300, 900);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), z(rng));
    const auto px = c.project(p);
    ASSERT_TRUE(px.has_value());
    const auto r = c.ray(*px);
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR((*r - p.normalized()).norm(), 0, 1e-9);
  }
  EXPECT_FALSE(c.project({0, 0, -100}).has_value());
}

}  // namespace
}  // namespace fabmark::geometry
