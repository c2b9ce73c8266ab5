// SPDX-License-Identifier: MIT
#include "app/sim/default_scene.hpp"

#include <cmath>
#include <numbers>

#include "app/geometry/bvh.hpp"

namespace fabmark::sim {

markers::MarkerLayout cone_test_layout(const geometry::TriangleMesh& cone, double marker_size_mm) {
  struct Ring {
    double z;
    std::vector<double> degrees;
  };
  const Ring rings[] = {
      {15, {0, 55, 118, 170, 235, 290}}, {38, {25, 92, 140, 205, 262, 330}}, {60, {10, 100, 190, 300}}, {80, {60}}};
  const geometry::Bvh bvh(cone);
  const auto b = cone.bounds();
  const double radius = 0.5 * b.size().x(), height = b.size().z(), base = b.min.z();
  markers::MarkerLayout layout;
  layout.mesh = "cone";
  for (const auto& ring : rings) {
    for (double deg : ring.degrees) {
      const double a = deg * std::numbers::pi / 180;
      const double r = radius * (1 - ring.z / height);
      // Snap onto the tessellated surface so the marker lies on what is rendered.
      const Eigen::Vector3f guess(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                                  static_cast<float>(base + ring.z));
      const auto snapped = bvh.closest_point(guess);
      markers::MarkerPlacement m;
      m.centre = snapped.point.cast<double>();
      m.normal = cone.face_normal(snapped.triangle).cast<double>();
      const Eigen::Vector3d up_slant = (Eigen::Vector3d(0, 0, base + height) - m.centre);
      m.tangent = (up_slant - up_slant.dot(m.normal) * m.normal).normalized();
      m.size = marker_size_mm;
      layout.markers.push_back(m);
    }
  }
  layout.compute_distances();
  return layout;
}

}  // namespace fabmark::sim
