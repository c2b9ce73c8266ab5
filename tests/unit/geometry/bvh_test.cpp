// SPDX-License-Identifier: MIT
#include "app/geometry/bvh.hpp"

#include <gtest/gtest.h>

#include <random>

#include "app/geometry/primitives.hpp"

namespace fabmark::geometry {
namespace {

TEST(Bvh, RayHitsTheBallAtTheAnalyticDistance) {
  const TriangleMesh ball = make_ball(50, 128, 64);
  const Bvh bvh(ball);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-30, 30);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3f o(u(rng), u(rng), -300);
    const auto hit = bvh.intersect(o, Eigen::Vector3f::UnitZ());
    ASSERT_TRUE(hit.has_value());
    const float analytic = 300 - std::sqrt(50 * 50 - o.x() * o.x() - o.y() * o.y());
    // The tessellation lies inside the sphere by at most r(1 - cos(pi / 64)) = 0.06 mm.
    EXPECT_NEAR(hit->t, analytic, 0.1f);
  }
  EXPECT_FALSE(bvh.intersect({80, 0, -300}, Eigen::Vector3f::UnitZ()).has_value());
  EXPECT_TRUE(bvh.occluded({0, 0, -300}, Eigen::Vector3f::UnitZ(), 400));
  EXPECT_FALSE(bvh.occluded({0, 0, -300}, Eigen::Vector3f::UnitZ(), 200));
}

TEST(Bvh, ClosestPointMatchesBruteForce) {
  const TriangleMesh cone = make_cone();
  const Bvh bvh(cone);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-120, 120);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    const ClosestPoint c = bvh.closest_point(p);
    float best = 1e30f;
    for (const auto& v : cone.vertices) best = std::min(best, (v - p).norm());
    EXPECT_LE(c.distance, best + 1e-4f);  // never farther than the nearest vertex
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-3f);
  }
  // A point above the base centre: the base is 5 mm away.
  EXPECT_NEAR(bvh.closest_point({0, 0, -5}).distance, 5.0f, 1e-4f);
}

}  // namespace
}  // namespace fabmark::geometry
