// SPDX-License-Identifier: MIT
// Refinement under the markers keeps a closed mesh closed and its volume, and
// meets the edge limit where it was asked to.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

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

}  // namespace
}  // namespace fabmark::fabrication
