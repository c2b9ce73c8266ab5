// SPDX-License-Identifier: MIT
// Conforming refinement of a mesh where markers are: every edge that comes within
// a region's radius and is longer than its limit is split at its midpoint, and
// each triangle is re-triangulated by how many of its edges were split (1 -> 2,
// 2 -> 3, 3 -> 4 triangles). An edge is split for both triangles that share it, so
// no T-junction appears: a closed mesh stays closed, and since midpoints lie on
// the old edges the surface (and the volume) is unchanged.
#pragma once

#include <Eigen/Core>
#include <span>

#include "app/geometry/mesh.hpp"

namespace fabmark::fabrication {

struct RefineRegion {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float radius_mm = 0;
  float max_edge_mm = 1;
};

// Normals are recomputed; colours and texture coordinates are dropped.
geometry::TriangleMesh refine_near(const geometry::TriangleMesh& mesh, std::span<const RefineRegion> regions);

}  // namespace fabmark::fabrication
