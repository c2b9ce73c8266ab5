// SPDX-License-Identifier: MIT
// The mesh's texture coordinates as the target needs them per pixel: for each
// triangle the affine map from a model-frame point in its plane to (u, v). A
// pixel's G-buffer has the triangle and the surface point; the barycentric
// coordinates of that point are its dot products with the dual basis of the
// triangle's edges (precomputed here once per mesh), so the frame path does two
// dot products and no division per pixel. The same map evaluated at a
// neighbouring pixel's point gives the UV footprint of a pixel for the level of
// detail, continued smoothly across the triangle's edges and across a UV seam
// (the neighbour's own triangle may sit on the other side of the seam).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "app/geometry/mesh.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

class TriangleUvs {
 public:
  TriangleUvs() = default;
  // Empty (has_uvs() false) when the mesh has no corner_uvs.
  explicit TriangleUvs(const geometry::TriangleMesh& mesh);

  [[nodiscard]] bool has_uvs() const noexcept { return !maps_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return maps_.size(); }
  // UV of a point (model frame, mm) through triangle t's map; a point off the
  // plane is taken along the normal onto it. t must be < size().
  [[nodiscard]] Eigen::Vector2f uv(std::size_t t, const Eigen::Vector3f& point_model) const noexcept {
    const Map& m = maps_[t];
    const Eigen::Vector3f p = point_model - m.origin;
    return m.uv0 + p.dot(m.dual1) * m.duv1 + p.dot(m.dual2) * m.duv2;
  }

 private:
  struct Map {
    Eigen::Vector3f origin;        // corner 0
    Eigen::Vector3f dual1, dual2;  // dual basis of the edges: dot(corner k - corner 0, dual j) = [k == j]
    Eigen::Vector2f uv0, duv1, duv2;
  };
  std::vector<Map> maps_;
};

}  // namespace fabmark::compensation
