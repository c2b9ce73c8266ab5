// SPDX-License-Identifier: MIT
#include "app/fabrication/refine.hpp"

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace fabmark::fabrication {
namespace {

float segment_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& p) {
  const Eigen::Vector3f ab = b - a;
  const float len2 = ab.squaredNorm();
  const float t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
  return (a + t * ab - p).norm();
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

bool too_long(const Eigen::Vector3f& a, const Eigen::Vector3f& b, std::span<const RefineRegion> regions) {
  const float len = (b - a).norm();
  for (const auto& r : regions) {
    if (len > r.max_edge_mm && segment_distance(a, b, r.centre) <= r.radius_mm) return true;
  }
  return false;
}

}  // namespace

geometry::TriangleMesh refine_near(const geometry::TriangleMesh& mesh, std::span<const RefineRegion> regions) {
  geometry::TriangleMesh out;
  out.vertices = mesh.vertices;
  out.triangles = mesh.triangles;
  // A split vertex takes its edge's normals interpolated: recomputed normals would
  // be the flat facet's inside each split facet and the averaged one on its edges,
  // so a smooth shading (a viewer's, the virtual rig's) would band where the
  // refinement went.
  const bool carry_normals = mesh.normals.size() == mesh.vertices.size();
  if (carry_normals) out.normals = mesh.normals;
  // Each pass at least halves every edge it splits, so the passes are bounded by
  // log2(longest edge / smallest limit); 40 covers 1e12.
  for (int pass = 0; pass < 40; ++pass) {
    std::unordered_map<std::uint64_t, std::uint32_t> midpoint;
    for (const auto& t : out.triangles) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        const auto key = edge_key(a, b);
        if (midpoint.count(key) != 0) continue;
        if (!too_long(out.vertices[a], out.vertices[b], regions)) continue;
        midpoint[key] = static_cast<std::uint32_t>(out.vertices.size());
        out.vertices.push_back(0.5f * (out.vertices[a] + out.vertices[b]));
        // Not normalised until the end: the midpoints of midpoints then hold the
        // corners' normals linearly interpolated, as a renderer shades the
        // unrefined triangle there.
        if (carry_normals) out.normals.push_back(0.5f * (out.normals[a] + out.normals[b]));
      }
    }
    if (midpoint.empty()) break;
    std::vector<geometry::Triangle> next;
    next.reserve(out.triangles.size() * 2);
    for (const auto& t : out.triangles) {
      std::int64_t mid[3];  // midpoint of edge k (t[k] -> t[k+1]), -1 if kept
      int split = 0;
      for (int k = 0; k < 3; ++k) {
        const auto it = midpoint.find(edge_key(t[k], t[(k + 1) % 3]));
        mid[k] = it == midpoint.end() ? std::int64_t{-1} : static_cast<std::int64_t>(it->second);
        split += mid[k] >= 0 ? 1 : 0;
      }
      if (split == 0) {
        next.push_back(t);
      } else if (split == 3) {
        const auto m0 = static_cast<std::uint32_t>(mid[0]), m1 = static_cast<std::uint32_t>(mid[1]),
                   m2 = static_cast<std::uint32_t>(mid[2]);
        next.push_back({t[0], m0, m2});
        next.push_back({m0, t[1], m1});
        next.push_back({m2, m1, t[2]});
        next.push_back({m0, m1, m2});
      } else {
        // Rotate so the corners are (a, b, c) with edge a->b split.
        int r = 0;
        if (split == 1) {
          while (mid[r] < 0) ++r;
        } else {
          while (mid[r] < 0 || mid[(r + 1) % 3] < 0) r = (r + 1) % 3;  // a->b and b->c split, c->a kept
        }
        const std::uint32_t a = t[r], b = t[(r + 1) % 3], c = t[(r + 2) % 3];
        const auto mab = static_cast<std::uint32_t>(mid[r]);
        if (split == 1) {
          next.push_back({a, mab, c});
          next.push_back({mab, b, c});
        } else {
          const auto mbc = static_cast<std::uint32_t>(mid[(r + 1) % 3]);
          next.push_back({mab, b, mbc});
          // The quad a, mab, mbc, c: cut along its shorter diagonal.
          if ((out.vertices[a] - out.vertices[mbc]).squaredNorm() <=
              (out.vertices[mab] - out.vertices[c]).squaredNorm()) {
            next.push_back({a, mab, mbc});
            next.push_back({a, mbc, c});
          } else {
            next.push_back({a, mab, c});
            next.push_back({mab, mbc, c});
          }
        }
      }
    }
    out.triangles = std::move(next);
  }
  if (carry_normals) {
    for (auto& n : out.normals)
      if (n.norm() > 0) n.normalize();
  } else {
    out.compute_vertex_normals();
  }
  return out;
}

}  // namespace fabmark::fabrication
