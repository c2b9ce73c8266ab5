// SPDX-License-Identifier: MIT
// The dark parts of the marker as triangulated regions of its tangent plane (mm,
// coordinates a along the tangent, b along the bitangent; triangles
// counter-clockwise seen from the marker's outside), for the inlays.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "app/geometry/mesh.hpp"

namespace fabmark::fabrication {

struct PlanarRegion {
  std::vector<Eigen::Vector2d> points;
  std::vector<geometry::Triangle> triangles;
};

// The ring between radii r_in and r_out: `segments` around, `rings` across.
PlanarRegion annulus(double r_in, double r_out, int segments, int rings);

// Quadrant I of the disk of `radius`, less a strip of `inset` along both axes,
// rotated by `turns` quarter turns: a fan about its corner (inset, inset),
// `segments` along the arc, `rings` from corner to arc.
PlanarRegion quadrant(double radius, double inset, int turns, int segments, int rings);

}  // namespace fabmark::fabrication
