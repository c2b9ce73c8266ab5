// SPDX-License-Identifier: MIT
#include "app/fabrication/planar_region.hpp"

#include <cmath>
#include <numbers>

namespace fabmark::fabrication {

PlanarRegion annulus(double r_in, double r_out, int segments, int rings) {
  PlanarRegion out;
  for (int k = 0; k <= rings; ++k) {
    const double r = r_in + (r_out - r_in) * k / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      out.points.emplace_back(r * std::cos(phi), r * std::sin(phi));
    }
  }
  auto at = [segments](int k, int j) { return static_cast<std::uint32_t>(k * segments + (j % segments)); };
  for (int k = 0; k < rings; ++k) {
    for (int j = 0; j < segments; ++j) {
      // Outwards, then around counter-clockwise, then back in.
      out.triangles.push_back({at(k, j), at(k + 1, j), at(k + 1, j + 1)});
      out.triangles.push_back({at(k, j), at(k + 1, j + 1), at(k, j + 1)});
    }
  }
  return out;
}

PlanarRegion quadrant(double radius, double inset, int turns, int segments, int rings) {
  PlanarRegion out;
  const Eigen::Vector2d corner(inset, inset);
  out.points.push_back(corner);
  for (int k = 1; k <= rings; ++k) {
    for (int j = 0; j <= segments; ++j) {
      const double phi = 0.5 * std::numbers::pi * j / segments;
      const Eigen::Vector2d d(std::cos(phi), std::sin(phi));
      // Where the ray from the corner leaves the disk: |corner + t d| = radius.
      const double p = corner.dot(d);
      const double t = -p + std::sqrt(p * p - corner.squaredNorm() + radius * radius);
      out.points.push_back(corner + (t * k / rings) * d);
    }
  }
  auto at = [segments](int k, int j) { return static_cast<std::uint32_t>(1 + (k - 1) * (segments + 1) + j); };
  for (int j = 0; j < segments; ++j) out.triangles.push_back({0, at(1, j), at(1, j + 1)});
  for (int k = 1; k < rings; ++k) {
    for (int j = 0; j < segments; ++j) {
      out.triangles.push_back({at(k, j), at(k + 1, j), at(k + 1, j + 1)});
      out.triangles.push_back({at(k, j), at(k + 1, j + 1), at(k, j + 1)});
    }
  }
  // A quarter turn is (a, b) -> (-b, a): orientation is kept.
  for (auto& q : out.points) {
    for (int i = 0; i < turns; ++i) q = Eigen::Vector2d(-q.y(), q.x());
  }
  return out;
}

}  // namespace fabmark::fabrication
