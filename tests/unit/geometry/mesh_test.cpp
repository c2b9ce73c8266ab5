// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <numbers>

#include "app/geometry/mesh.hpp"
#include "app/geometry/primitives.hpp"
#include "app/geometry/surface_sampling.hpp"

namespace fabmark::geometry {
namespace {

void expect_box(const TriangleMesh& m, Eigen::Vector3f size) {
  const Bounds b = m.bounds();
  EXPECT_NEAR(b.size().x(), size.x(), 1e-4);
  EXPECT_NEAR(b.size().y(), size.y(), 1e-4);
  EXPECT_NEAR(b.size().z(), size.z(), 1e-4);
}

// Every face normal points away from the interior (the centroid of a convex body).
void expect_outward(const TriangleMesh& m) {
  const Eigen::Vector3f c = m.bounds().centre();
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    const Eigen::Vector3f centroid = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3;
    EXPECT_GT(m.face_normal(i).dot(centroid - c), 0) << "face " << i;
  }
}

TEST(Primitives, ConeIsThePapersHundredMillimetreCone) {
  const TriangleMesh m = make_cone();
  EXPECT_TRUE(m.validate().is_ok());
  EXPECT_TRUE(m.is_watertight());
  expect_box(m, {100, 100, 100});
  expect_outward(m);
  // Lateral + base area of a cone r = 50, h = 100 (a 96-gon, so within 0.5%).
  const double r = 50, h = 100;
  const double exact = std::numbers::pi * r * (r + std::sqrt(r * r + h * h));
  EXPECT_NEAR(m.surface_area() / exact, 1.0, 5e-3);
}

TEST(Primitives, BallCylinderCubeArewatertightWithTheStatedBox) {
  const TriangleMesh ball = make_ball(40);
  EXPECT_TRUE(ball.is_watertight());
  expect_box(ball, {80, 80, 80});
  expect_outward(ball);
  const TriangleMesh cyl = make_cylinder(30, 70);
  EXPECT_TRUE(cyl.is_watertight());
  expect_box(cyl, {60, 60, 70});
  expect_outward(cyl);
  const TriangleMesh cube = make_cube(25);
  EXPECT_TRUE(cube.is_watertight());
  expect_box(cube, {25, 25, 25});
  expect_outward(cube);
  EXPECT_NEAR(cube.surface_area(), 6 * 25 * 25, 1e-3);
  const TriangleMesh plate = make_plate(120, 80, 3);
  EXPECT_TRUE(plate.is_watertight());
  expect_box(plate, {120, 80, 3});
  EXPECT_NEAR(plate.bounds().max.z(), 0.0, 1e-6);
}

TEST(Mesh, WatertightCheckCatchesAHoleAndAFlippedFace) {
  TriangleMesh cube = make_cube(10);
  TriangleMesh holed = cube;
  holed.triangles.pop_back();
  EXPECT_FALSE(holed.is_watertight());
  TriangleMesh flipped = cube;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(flipped.is_watertight());
}

TEST(SurfaceSampling, IsAreaUniformAndDeterministic) {
  // A cube: each face holds 1/6 of the area, so ~1/6 of the samples.
  const TriangleMesh cube = make_cube(10);
  const auto a = sample_surface(cube, 60000, 7);
  const auto b = sample_surface(cube, 60000, 7);
  ASSERT_EQ(a.size(), 60000u);
  int top = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].position, b[i].position);
    if (std::abs(a[i].position.z() - 5) < 1e-4) ++top;
    EXPECT_LE(a[i].position.cwiseAbs().maxCoeff(), 5 + 1e-4);
  }
  // Binomial SD = sqrt(n p (1-p)) = 91; allow 5 SD.
  EXPECT_NEAR(top, 10000, 460);
  EXPECT_NE(sample_surface(cube, 10, 8)[0].position, a[0].position);
}

}  // namespace
}  // namespace fabmark::geometry
