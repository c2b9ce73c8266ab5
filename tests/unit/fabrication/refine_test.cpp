// SPDX-License-Identifier: MIT
// Refinement under the markers keeps a closed mesh closed and its volume, and
// meets the edge limit where it was asked to.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

#include "app/fabrication/refine.hpp"
#include "app/geometry/primitives.hpp"

namespace fabmark::fabrication {
namespace {

double volume(const geometry::TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

TEST(Refine, StaysClosedKeepsTheVolumeAndMeetsTheLimit) {
  const auto cone = geometry::make_cone();
  ASSERT_TRUE(cone.is_watertight());
  const std::vector<RefineRegion> regions = {{{30, 0, 40}, 8, 0.3f}, {{-10, 25, 50}, 5, 0.8f}};
  const auto fine = refine_near(cone, regions);
  EXPECT_TRUE(fine.is_watertight());
  EXPECT_GT(fine.triangles.size(), 20 * cone.triangles.size());
  // Midpoints lie on the old edges: the surface is the same, so is the volume
  // (float coordinates of a 100 mm object: 1e-6 relative).
  EXPECT_NEAR(volume(fine), volume(cone), 1e-6 * volume(cone));
  double longest_inside = 0;
  for (const auto& t : fine.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f a = fine.vertices[t[k]], b = fine.vertices[t[(k + 1) % 3]];
      // An edge wholly inside the first region.
      if ((a - regions[0].centre).norm() < 7 && (b - regions[0].centre).norm() < 7)
        longest_inside = std::max(longest_inside, static_cast<double>((a - b).norm()));
    }
  }
  EXPECT_LE(longest_inside, 0.3 + 1e-5);
  EXPECT_GT(longest_inside, 0.3 / 2);  // each split halves: no more than needed
}

// The normal the unrefined mesh shades point p with: the corner normals of the
// triangle p lies in (the nearest plane among those whose triangle holds p)
// interpolated at p's barycentric coordinates, in double; zero if none holds it.
Eigen::Vector3d shading_normal(const geometry::TriangleMesh& m, const Eigen::Vector3f& point) {
  const Eigen::Vector3d p = point.cast<double>();
  double nearest = 1e-3;  // mm: p is on the surface
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() == 0) continue;
    const double off = std::abs(n.normalized().dot(p - a));
    if (off >= nearest) continue;
    const double area2 = n.squaredNorm();
    const double u = (c - b).cross(p - b).dot(n) / area2, v = (a - c).cross(p - c).dot(n) / area2, w = 1 - u - v;
    if (u < -1e-6 || v < -1e-6 || w < -1e-6) continue;
    nearest = off;
    best =
        (u * m.normals[t[0]].cast<double>() + v * m.normals[t[1]].cast<double>() + w * m.normals[t[2]].cast<double>())
            .normalized();
  }
  return best;
}

TEST(Refine, SplitVerticesKeepTheSmoothShadingOfTheirEdge) {
  const auto cone = geometry::make_cone();
  ASSERT_EQ(cone.normals.size(), cone.vertices.size());
  const std::vector<RefineRegion> regions = {{{30, 0, 40}, 6, 1.0f}};
  const auto fine = refine_near(cone, regions);
  ASSERT_EQ(fine.normals.size(), fine.vertices.size());
  ASSERT_GT(fine.vertices.size(), cone.vertices.size() + 50);
  // Every new vertex is shaded as the unrefined surface is at that point: a
  // normal recomputed from the split triangles would be the flat facet's there
  // (up to half of a facet's 3.75 degrees on the cone's 96). The refinement
  // interpolates in float: a relative 1e-6 of normals 60 degrees apart is
  // 1e-4 degree; 0.01 leaves room for the vertices' own float rounding.
  double worst_deg = 0;
  for (std::size_t v = cone.vertices.size(); v < fine.vertices.size(); ++v) {
    const Eigen::Vector3d expected = shading_normal(cone, fine.vertices[v]);
    ASSERT_GT(expected.norm(), 0.5) << v;
    // The angle by atan2: acos of a float normal's dot product reads its length's
    // rounding (1e-7) as 0.015 degree.
    const Eigen::Vector3d got = fine.normals[v].cast<double>();
    const double d = std::atan2(expected.cross(got).norm(), expected.dot(got)) * 180 / M_PI;
    worst_deg = std::max(worst_deg, d);
  }
  EXPECT_LE(worst_deg, 0.01);
}

}  // namespace
}  // namespace fabmark::fabrication
