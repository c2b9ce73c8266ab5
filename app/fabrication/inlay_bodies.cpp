// SPDX-License-Identifier: MIT
#include "app/fabrication/inlay_bodies.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "app/fabrication/planar_region.hpp"
#include "app/geometry/bvh.hpp"
#include "app/markers/marker_geometry.hpp"

namespace fabmark::fabrication {
namespace {

// The inlay's mesh follows the surface: points at most kSpacingMm apart (a sagitta
// of h^2 / 8R = 0.001 mm on the cone's side, R >= 25 mm), and its outline's
// circles within kChordMm of the true circle.
constexpr double kSpacingMm = 0.5;
constexpr double kChordMm = 0.01;
constexpr double kCoverToleranceMm = 0.02;

int segments_for(double radius) {
  const double by_spacing = 2 * std::numbers::pi * radius / kSpacingMm;
  const double by_chord = std::numbers::pi / std::acos(1 - std::min(0.5, kChordMm / radius));
  const int n = static_cast<int>(std::ceil(std::max({by_spacing, by_chord, 16.0})));
  return (n + 3) / 4 * 4;
}

// Odd number of crossings along a fixed ray: inside. The direction is off every
// axis so the ray does not run along the primitives' edges.
bool inside(const geometry::Bvh& bvh, const Eigen::Vector3f& p) {
  const Eigen::Vector3f d = Eigen::Vector3f(0.5773f, 0.5774f, 0.5775f).normalized();
  Eigen::Vector3f o = p;
  int crossings = 0;
  for (int hop = 0; hop < 256; ++hop) {
    const auto hit = bvh.intersect(o, d);
    if (!hit) break;
    ++crossings;
    o = o + (hit->t + 1e-4f) * d;
  }
  return crossings % 2 == 1;
}

// Adds `region` of marker `mk`, extruded under the surface, as one closed shell.
Status add_inlay(const geometry::TriangleMesh& mesh, const geometry::Bvh& bvh, const markers::MarkerPlacement& mk,
                 std::size_t index, const PlanarRegion& region, const ExportOptions& o, const std::string& name,
                 geometry::TriangleMesh& inlays) {
  const auto base = static_cast<std::uint32_t>(inlays.vertices.size());
  const auto n = static_cast<std::uint32_t>(region.points.size());
  const Eigen::Vector3d bitangent = mk.bitangent();
  const double lift = 0.25 * mk.size;  // the printed side (markers/printed_marker.hpp)
  std::vector<Eigen::Vector3f> top(n), bottom(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& q = region.points[i];
    const Eigen::Vector3d on_plane = mk.centre + q.x() * mk.tangent + q.y() * bitangent;
    Eigen::Vector3f origin = (on_plane + lift * mk.normal).cast<float>();
    auto hit = bvh.intersect(origin, (-mk.normal).cast<float>(), static_cast<float>(2 * lift));
    // A ray down an edge between two facets can slip through both; a nudge of
    // 1e-4 mm in the plane (far below any printer) finds one of them.
    for (int nudge = 0; nudge < 4 && !hit; ++nudge) {
      const double e = 1e-4;
      const Eigen::Vector3d d = (nudge & 1 ? e : -e) * mk.tangent + (nudge & 2 ? e : -e) * bitangent;
      origin = (on_plane + d + lift * mk.normal).cast<float>();
      hit = bvh.intersect(origin, (-mk.normal).cast<float>(), static_cast<float>(2 * lift));
    }
    if (!hit) {
      return Status::error(ErrorCode::invalid_argument,
                           "%s: markers[%zu]: no surface under its inlay at (%.2f, %.2f) mm from the centre; expected "
                           "the marker wholly on the surface",
                           name.c_str(), index, q.x(), q.y());
    }
    const Eigen::Vector3f surface = origin - hit->t * mk.normal.cast<float>();
    const Eigen::Vector3f normal = mesh.face_normal(hit->triangle);
    top[i] = surface - static_cast<float>(o.cover_mm) * normal;
    // Where the surface is concave a neighbouring facet comes nearer than the
    // cover: sink the point along -n until the nearest surface is a cover away.
    for (int step = 0; step < 8; ++step) {
      const float gap = static_cast<float>(o.cover_mm) - bvh.closest_point(top[i]).distance;
      if (gap <= 1e-4f) break;
      top[i] -= gap * mk.normal.cast<float>();
    }
    bottom[i] = top[i] - static_cast<float>(o.inlay_depth_mm) * mk.normal.cast<float>();
  }
  // Every inlay point inside the object. The top keeps the full cover from every
  // surface (the markers' side is the one seen); the bottom keeps one FDM layer
  // (kMinFloorMm) from any surface, so a marker near an edge or on a thin part is
  // still closed off where the cover is not seen (the base, the inside of a
  // rim). kCoverToleranceMm: where the surface is concave the cover laid along
  // one facet's normal comes a little nearer its neighbour; a tenth of a 0.2 mm
  // layer is below what the printer can lay.
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3f& p = side == 0 ? top[i] : bottom[i];
      const double need = side == 0 ? o.cover_mm : kMinFloorMm;
      const bool in = inside(bvh, p);
      const float depth = in ? bvh.closest_point(p).distance : 0.0f;
      if (!in || depth < need - kCoverToleranceMm) {
        return Status::error(ErrorCode::invalid_argument,
                             "%s: markers[%zu]: its inlay's %s (%.2f mm deep under a %.2f mm cover) would come "
                             "within %.3f mm of a surface; expected %.2f mm: move the marker from the edge or lower "
                             "--inlay-depth/--cover",
                             name.c_str(), index, side == 0 ? "top" : "bottom", o.inlay_depth_mm, o.cover_mm, depth,
                             need);
      }
    }
  }
  inlays.vertices.insert(inlays.vertices.end(), top.begin(), top.end());
  inlays.vertices.insert(inlays.vertices.end(), bottom.begin(), bottom.end());
  // Top faces outwards (towards the surface), bottom faces reversed.
  std::unordered_map<std::uint64_t, int> directed;
  auto key = [](std::uint32_t a, std::uint32_t b) { return (static_cast<std::uint64_t>(a) << 32) | b; };
  for (const auto& t : region.triangles) {
    inlays.triangles.push_back({base + t[0], base + t[1], base + t[2]});
    inlays.triangles.push_back({base + n + t[0], base + n + t[2], base + n + t[1]});
    for (int k = 0; k < 3; ++k) ++directed[key(t[k], t[(k + 1) % 3])];
  }
  // The outline: edges without their reverse. Wall quad for u -> v (region on its left).
  for (const auto& [k, count] : directed) {
    const auto u = static_cast<std::uint32_t>(k >> 32), v = static_cast<std::uint32_t>(k & 0xffffffffu);
    if (directed.count(key(v, u)) != 0) continue;
    inlays.triangles.push_back({base + v, base + u, base + n + u});
    inlays.triangles.push_back({base + v, base + n + u, base + n + v});
  }
  return Status::ok();
}

}  // namespace

double enclosed_volume(const geometry::TriangleMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

Result<InlayBodies> make_inlay_bodies(const geometry::TriangleMesh& mesh, const markers::MarkerLayout& layout,
                                      const ExportOptions& o, const std::string& name) {
  if (!mesh.is_watertight()) {
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the mesh is not closed (an edge is not shared by exactly two faces); a two-body print "
                         "needs a closed mesh to split",
                         name.c_str());
  }
  const geometry::Bvh bvh(mesh);
  InlayBodies out;
  for (std::size_t m = 0; m < layout.markers.size(); ++m) {
    const auto& mk = layout.markers[m];
    const double s = mk.size;
    const double r_out = markers::kRingOuter * s, r_in = markers::kRingInner * s, r_check = markers::kCheckerRadius * s;
    const int rings = std::max(1, static_cast<int>(std::ceil((r_out - r_in) / kSpacingMm)));
    const int quadrant_rings = std::max(1, static_cast<int>(std::ceil(r_check / kSpacingMm)));
    const int arc = std::max(4, segments_for(r_check) / 4);
    for (const PlanarRegion& region :
         {annulus(r_in, r_out, segments_for(r_out), rings), quadrant(r_check, kCheckerInsetMm, 0, arc, quadrant_rings),
          quadrant(r_check, kCheckerInsetMm, 2, arc, quadrant_rings)}) {
      FABMARK_TRY(add_inlay(mesh, bvh, mk, m, region, o, name, out.inlays));
    }
  }
  // The white body: the object, with every inlay's shell turned inside out.
  out.white.vertices = mesh.vertices;
  out.white.triangles = mesh.triangles;
  const auto offset = static_cast<std::uint32_t>(out.white.vertices.size());
  out.white.vertices.insert(out.white.vertices.end(), out.inlays.vertices.begin(), out.inlays.vertices.end());
  for (const auto& t : out.inlays.triangles)
    out.white.triangles.push_back({offset + t[0], offset + t[2], offset + t[1]});
  if (!out.inlays.is_watertight() || !out.white.is_watertight()) {
    return Status::error(ErrorCode::internal, "%s: the inlay bodies came out open", name.c_str());
  }
  out.white.compute_vertex_normals();
  out.inlays.compute_vertex_normals();
  out.original_volume_mm3 = enclosed_volume(mesh);
  out.white_volume_mm3 = enclosed_volume(out.white);
  out.inlay_volume_mm3 = enclosed_volume(out.inlays);
  return out;
}

}  // namespace fabmark::fabrication
