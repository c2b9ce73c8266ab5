// SPDX-License-Identifier: MIT
#include "app/geometry/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <unordered_map>

namespace fabmark::geometry {

Bounds TriangleMesh::bounds() const noexcept {
  Bounds b;
  for (const auto& v : vertices) b.extend(v);
  return b;
}

Eigen::Vector3f TriangleMesh::face_normal(std::size_t i) const noexcept {
  const auto& t = triangles[i];
  const Eigen::Vector3f n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
  const float len = n.norm();
  return len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
}

double TriangleMesh::face_area(std::size_t i) const noexcept {
  const auto& t = triangles[i];
  const Eigen::Vector3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                        c = vertices[t[2]].cast<double>();
  return 0.5 * (b - a).cross(c - a).norm();
}

double TriangleMesh::surface_area() const noexcept {
  double s = 0;
  for (std::size_t i = 0; i < triangles.size(); ++i) s += face_area(i);
  return s;
}

void TriangleMesh::compute_vertex_normals() {
  std::vector<Eigen::Vector3d> acc(vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                          c = vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 * area: area weighting
    for (auto i : t) acc[i] += n;
  }
  normals.resize(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const double len = acc[i].norm();
    normals[i] = len > 0 ? Eigen::Vector3f((acc[i] / len).cast<float>()) : Eigen::Vector3f::UnitZ();
  }
}

Status TriangleMesh::validate() const {
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      return Status::error(ErrorCode::invalid_argument, "vertex %zu has a coordinate that is not a finite number", i);
    }
  }
  if (!normals.empty() && normals.size() != vertices.size()) {
    return Status::error(ErrorCode::invalid_argument, "%zu normals for %zu vertices", normals.size(), vertices.size());
  }
  if (!colours.empty() && colours.size() != vertices.size()) {
    return Status::error(ErrorCode::invalid_argument, "%zu colours for %zu vertices", colours.size(), vertices.size());
  }
  if (!corner_uvs.empty() && corner_uvs.size() != triangles.size()) {
    return Status::error(ErrorCode::invalid_argument, "texture coordinates for %zu faces but there are %zu faces",
                         corner_uvs.size(), triangles.size());
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    for (auto v : t) {
      if (v >= vertices.size()) {
        return Status::error(ErrorCode::out_of_range, "face %zu refers to vertex %u but there are only %zu vertices", i,
                             v, vertices.size());
      }
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      return Status::error(ErrorCode::invalid_argument, "face %zu repeats a vertex (%u %u %u)", i, t[0], t[1], t[2]);
    }
  }
  return Status::ok();
}

bool TriangleMesh::is_watertight() const {
  // Directed edge counts: closed + consistently oriented means each directed edge
  // appears once and its reverse appears once.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(triangles.size() * 3);
  auto key = [](std::uint32_t a, std::uint32_t b) { return (static_cast<std::uint64_t>(a) << 32) | b; };
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) ++directed[key(t[k], t[(k + 1) % 3])];
  }
  for (const auto& [k, count] : directed) {
    if (count != 1) return false;
    const auto a = static_cast<std::uint32_t>(k >> 32), b = static_cast<std::uint32_t>(k & 0xffffffffu);
    const auto rev = directed.find(key(b, a));
    if (rev == directed.end() || rev->second != 1) return false;
  }
  return !triangles.empty();
}

void TriangleMesh::fit_to_box(float largest_extent_mm, const Eigen::Vector3f& centre) {
  const Bounds b = bounds();
  const float extent = b.size().maxCoeff();
  const float s = extent > 0 ? largest_extent_mm / extent : 1.0f;
  const Eigen::Vector3f c = b.centre();
  for (auto& v : vertices) v = (v - c) * s + centre;
}

void TriangleMesh::transform(const Eigen::Matrix3f& R, const Eigen::Vector3f& t) {
  for (auto& v : vertices) v = R * v + t;
  for (auto& n : normals) n = R * n;
}

}  // namespace fabmark::geometry
