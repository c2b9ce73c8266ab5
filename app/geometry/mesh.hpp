// SPDX-License-Identifier: MIT
// An indexed triangle mesh in model coordinates (mm), with per-vertex normals and,
// when a file carries them, per-vertex colours or per-corner texture coordinates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::geometry {

using Triangle = std::array<std::uint32_t, 3>;  // counter-clockwise seen from outside

struct Bounds {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(1e30f);
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-1e30f);
  void extend(const Eigen::Vector3f& p) noexcept {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Bounds& b) noexcept {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  [[nodiscard]] Eigen::Vector3f size() const noexcept { return max - min; }
  [[nodiscard]] Eigen::Vector3f centre() const noexcept { return 0.5f * (min + max); }
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  // per vertex; empty until computed or read
  std::vector<Triangle> triangles;
  // Optional: per-vertex colour (RGB 0-255; PLY red, green, blue), empty when absent.
  std::vector<std::array<std::uint8_t, 3>> colours;
  // Optional: texture coordinates of each triangle's corners (OBJ vt), empty when absent.
  std::vector<std::array<Eigen::Vector2f, 3>> corner_uvs;

  [[nodiscard]] Bounds bounds() const noexcept;
  [[nodiscard]] Eigen::Vector3f face_normal(std::size_t triangle) const noexcept;  // unit
  [[nodiscard]] double face_area(std::size_t triangle) const noexcept;
  [[nodiscard]] double surface_area() const noexcept;
  // Area-weighted average of adjacent face normals.
  void compute_vertex_normals();
  // Finite coordinates, indices in range, no degenerate index triples.
  [[nodiscard]] Status validate() const;
  // Every undirected edge is shared by exactly two triangles, used once in each
  // direction (closed and consistently oriented).
  [[nodiscard]] bool is_watertight() const;
  // Scales uniformly about the bounding-box centre so the largest extent matches,
  // then moves the centre to `centre`.
  void fit_to_box(float largest_extent_mm, const Eigen::Vector3f& centre = Eigen::Vector3f::Zero());
  void transform(const Eigen::Matrix3f& R, const Eigen::Vector3f& t);
};

}  // namespace fabmark::geometry
