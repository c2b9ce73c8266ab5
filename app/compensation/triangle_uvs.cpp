// SPDX-License-Identifier: MIT
#include "app/compensation/triangle_uvs.hpp"

namespace fabmark::compensation {

TriangleUvs::TriangleUvs(const geometry::TriangleMesh& mesh) {
  if (mesh.corner_uvs.size() != mesh.triangles.size()) return;  // validate() refuses any other count
  maps_.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const auto& uvs = mesh.corner_uvs[t];
    Map& m = maps_[t];
    m.origin = mesh.vertices[tri[0]];
    // Solved in double: long thin triangles make the Gram matrix badly conditioned.
    const Eigen::Vector3d e1 = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cast<double>();
    const Eigen::Vector3d e2 = (mesh.vertices[tri[2]] - mesh.vertices[tri[0]]).cast<double>();
    const double g11 = e1.dot(e1), g12 = e1.dot(e2), g22 = e2.dot(e2);
    const double det = g11 * g22 - g12 * g12;
    if (!(det > 0)) {  // degenerate (validate() lets zero-area triangles by): the UV of corner 0
      m.dual1 = m.dual2 = Eigen::Vector3f::Zero();
    } else {
      m.dual1 = ((g22 * e1 - g12 * e2) / det).cast<float>();
      m.dual2 = ((g11 * e2 - g12 * e1) / det).cast<float>();
    }
    m.uv0 = uvs[0];
    m.duv1 = uvs[1] - uvs[0];
    m.duv2 = uvs[2] - uvs[0];
  }
}

}  // namespace fabmark::compensation
