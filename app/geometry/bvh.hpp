// SPDX-License-Identifier: MIT
// Bounding volume hierarchy over a mesh's triangles for ray casts (visibility,
// Gray-code checks, viewpoint validity) and closest-point queries (marker snapping).
// Built once; queries are allocation-free and safe to run from many threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "app/geometry/mesh.hpp"

namespace fabmark::geometry {

struct RayHit {
  float t = 0;  // distance along the (unit) direction
  std::uint32_t triangle = 0;
  float u = 0, v = 0;  // barycentric weights of corners 1 and 2
};

struct ClosestPoint {
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  std::uint32_t triangle = 0;
  float distance = 0;
};

class Bvh {
 public:
  explicit Bvh(const TriangleMesh& mesh);  // keeps a reference: the mesh must outlive it

  [[nodiscard]] std::optional<RayHit> intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                                                float t_max = 1e30f) const noexcept;
  // True if anything lies on the segment before t_max (shadow / occlusion rays).
  [[nodiscard]] bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                              float t_max) const noexcept;
  [[nodiscard]] ClosestPoint closest_point(const Eigen::Vector3f& p) const noexcept;
  [[nodiscard]] std::size_t node_count() const noexcept { return nodes_.size(); }

 private:
  struct Node {
    Bounds box;
    std::uint32_t first = 0;  // leaf: first index into order_; inner: right child
    std::uint32_t count = 0;  // leaf: triangle count; inner: 0
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, std::vector<Eigen::Vector3f>& centroids);
  template <bool AnyHit>
  std::optional<RayHit> traverse(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_max) const noexcept;

  const TriangleMesh& mesh_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;
};

}  // namespace fabmark::geometry
