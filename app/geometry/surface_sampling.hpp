// SPDX-License-Identifier: MIT
// Area-uniform random points on a mesh surface (marker candidates, viewpoint
// checks): a triangle is chosen with probability proportional to its area, then a
// uniform point in it (Osada et al. 2002, eq. 1: P = (1 - sqrt(r1)) A +
// sqrt(r1)(1 - r2) B + sqrt(r1) r2 C).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "app/geometry/mesh.hpp"

namespace fabmark::geometry {

struct SurfaceSample {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // the face's normal
  std::uint32_t triangle = 0;
};

// Deterministic for a seed.
std::vector<SurfaceSample> sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

}  // namespace fabmark::geometry
