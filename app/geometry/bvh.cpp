// SPDX-License-Identifier: MIT
#include "app/geometry/bvh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace fabmark::geometry {
namespace {

constexpr std::uint32_t kLeafSize = 4;
constexpr int kStackDepth = 64;  // median splits: depth ~ log2(n / 4), far below 64

bool ray_box(const Bounds& b, const Eigen::Vector3f& o, const Eigen::Vector3f& inv_d, float t_max, float& t_near) {
  float t0 = 0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    float a = (b.min(k) - o(k)) * inv_d(k);
    float c = (b.max(k) - o(k)) * inv_d(k);
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return false;
  }
  t_near = t0;
  return true;
}

// Möller-Trumbore ray/triangle intersection.
bool ray_triangle(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& a,
                  const Eigen::Vector3f& b, const Eigen::Vector3f& c, float& t, float& u, float& v) {
  const Eigen::Vector3f e1 = b - a, e2 = c - a;
  const Eigen::Vector3f p = d.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-12f) return false;
  const float inv = 1.0f / det;
  const Eigen::Vector3f s = o - a;
  u = s.dot(p) * inv;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3f q = s.cross(e1);
  v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return false;
  t = e2.dot(q) * inv;
  return t > 1e-4f;
}

// Closest point on a triangle (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3f closest_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                    const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

float box_distance2(const Bounds& b, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = (b.min - p).cwiseMax(Eigen::Vector3f::Zero()).cwiseMax(p - b.max);
  return d.squaredNorm();
}

}  // namespace

Bvh::Bvh(const TriangleMesh& mesh) : mesh_(mesh) {
  const auto n = static_cast<std::uint32_t>(mesh.triangles.size());
  order_.resize(n);
  std::vector<Eigen::Vector3f> centroids(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    order_[i] = i;
    const auto& t = mesh.triangles[i];
    centroids[i] = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0f;
  }
  nodes_.reserve(2 * (n / kLeafSize + 1));
  if (n > 0) build(0, n, centroids);
}

std::uint32_t Bvh::build(std::uint32_t begin, std::uint32_t end, std::vector<Eigen::Vector3f>& centroids) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Bounds box, cbox;
  for (std::uint32_t i = begin; i < end; ++i) {
    const auto& t = mesh_.triangles[order_[i]];
    for (auto v : t) box.extend(mesh_.vertices[v]);
    cbox.extend(centroids[order_[i]]);
  }
  nodes_[index].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  int axis = 0;
  cbox.size().maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return centroids[a](axis) < centroids[b](axis); });
  build(begin, mid, centroids);  // left child is index + 1
  const std::uint32_t right = build(mid, end, centroids);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

template <bool AnyHit>
std::optional<RayHit> Bvh::traverse(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_max) const noexcept {
  if (nodes_.empty()) return std::nullopt;
  const Eigen::Vector3f inv_d(1.0f / d.x(), 1.0f / d.y(), 1.0f / d.z());
  std::uint32_t stack[kStackDepth];
  int top = 0;
  stack[top++] = 0;
  std::optional<RayHit> best;
  float t_best = t_max;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    float t_near = 0;
    if (!ray_box(node.box, o, inv_d, t_best, t_near)) continue;
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const auto& tri = mesh_.triangles[order_[i]];
        float t = 0, u = 0, v = 0;
        if (ray_triangle(o, d, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]], t, u, v) &&
            t < t_best) {
          t_best = t;
          best = RayHit{t, order_[i], u, v};
          if constexpr (AnyHit) return best;
        }
      }
    } else if (top + 2 <= kStackDepth) {
      const auto self = static_cast<std::uint32_t>(&node - nodes_.data());
      stack[top++] = node.first;
      stack[top++] = self + 1;
    }
  }
  return best;
}

std::optional<RayHit> Bvh::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                                     float t_max) const noexcept {
  return traverse<false>(origin, direction, t_max);
}

bool Bvh::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_max) const noexcept {
  return traverse<true>(origin, direction, t_max).has_value();
}

ClosestPoint Bvh::closest_point(const Eigen::Vector3f& p) const noexcept {
  ClosestPoint best;
  float best_d2 = 1e38f;
  if (nodes_.empty()) return best;
  std::uint32_t stack[kStackDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (box_distance2(node.box, p) >= best_d2) continue;
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const auto& tri = mesh_.triangles[order_[i]];
        const Eigen::Vector3f q =
            closest_on_triangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]);
        const float d2 = (q - p).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best = ClosestPoint{q, order_[i], std::sqrt(d2)};
        }
      }
    } else if (top + 2 <= kStackDepth) {
      const auto self = static_cast<std::uint32_t>(&node - nodes_.data());
      // Visit the nearer child first so the bound tightens sooner.
      const std::uint32_t l = self + 1, r = node.first;
      const bool left_first = box_distance2(nodes_[l].box, p) < box_distance2(nodes_[r].box, p);
      stack[top++] = left_first ? r : l;
      stack[top++] = left_first ? l : r;
    }
  }
  return best;
}

}  // namespace fabmark::geometry
