// SPDX-License-Identifier: MIT
#include "app/sim/inlaid_print.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "app/geometry/mesh_io.hpp"

namespace fabmark::sim {

namespace {

// The covering optics' reference: a 12 mm marker (units of s) under 0.4 mm.
constexpr double kReferenceSizeMm = 12.0, kReferenceCoverMm = 0.4;
constexpr double kIrBlurS = 0.03, kVisibleBlurS = 0.10;

// 3 x 3 samples at -1.2, 0, 1.2 sigma with the Gaussian's weights there: a
// symmetric kernel, so the outline is blurred but not moved.
constexpr float kTap = 1.2f;
const float kSide = std::exp(-0.5f * kTap * kTap);

struct PositionHash {
  std::size_t operator()(const std::array<std::uint32_t, 3>& k) const noexcept {
    return (static_cast<std::size_t>(k[0]) * 73856093u) ^ (static_cast<std::size_t>(k[1]) * 19349663u) ^
           (static_cast<std::size_t>(k[2]) * 83492791u);
  }
};
std::array<std::uint32_t, 3> key(const Eigen::Vector3f& v) {
  return {std::bit_cast<std::uint32_t>(v.x()), std::bit_cast<std::uint32_t>(v.y()),
          std::bit_cast<std::uint32_t>(v.z())};
}

}  // namespace

InlayOptics InlayOptics::covering(double cover_mm) {
  InlayOptics o;
  o.cover_mm = cover_mm;
  const double scale = kReferenceSizeMm * cover_mm / kReferenceCoverMm;
  o.ir_blur_mm = kIrBlurS * scale;
  o.visible_blur_mm = kVisibleBlurS * scale;
  return o;
}

InlaidPrint::InlaidPrint(const geometry::TriangleMesh& outer, geometry::TriangleMesh inlays, const InlayOptics& optics)
    : inlays_(std::move(inlays)), inlay_bvh_(inlays_), optics_(optics) {
  frames_.reserve(outer.triangles.size());
  for (std::size_t t = 0; t < outer.triangles.size(); ++t) {
    const Eigen::Vector3f n = outer.face_normal(t);
    const Eigen::Vector3f helper = std::abs(n.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
    const Eigen::Vector3f u = n.cross(helper).normalized();
    frames_.push_back({n, u, n.cross(u)});
  }
  // Three sigmas of the wider band beyond the cover's depth, and a margin for the
  // tangent plane leaving a curved surface.
  reach_ = static_cast<float>(optics_.cover_mm + 3 * std::max(optics_.ir_blur_mm, optics_.visible_blur_mm) + 0.5);
}

Result<std::unique_ptr<InlaidPrint>> InlaidPrint::create(const geometry::TriangleMesh& outer,
                                                         geometry::TriangleMesh inlays, const InlayOptics& optics) {
  if (outer.triangles.empty() || inlays.triangles.empty())
    return Status::error(ErrorCode::invalid_argument, "an inlaid print needs an outer surface and inlays");
  if (!(optics.cover_mm > 0) || !(optics.ir_blur_mm >= 0) || !(optics.visible_blur_mm >= 0))
    return Status::error(ErrorCode::invalid_argument, "an inlaid print needs a cover above 0 mm (got %.3f)",
                         optics.cover_mm);
  return std::unique_ptr<InlaidPrint>(new InlaidPrint(outer, std::move(inlays), optics));
}

float InlaidPrint::covered_share(const Eigen::Vector3f& p, const Frame& f, float sigma) const noexcept {
  // A ray down the normal from just above each sample finds an inlay's top when
  // there is one within twice the cover (the inlay lies under the cover, not
  // deeper; the surface curves away from the tangent plane by well under that).
  const auto lift = static_cast<float>(0.5 * optics_.cover_mm);
  const auto depth = static_cast<float>(lift + 2 * optics_.cover_mm);
  const Eigen::Vector3f down = -f.n;
  const auto under = [&](const Eigen::Vector3f& q) { return inlay_bvh_.occluded(q + lift * f.n, down, depth); };
  if (!(sigma > 0)) return under(p) ? 1.f : 0.f;
  float sum = 0, weight = 0;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b) {
      const float w = (a == 0 ? 1.f : kSide) * (b == 0 ? 1.f : kSide);
      weight += w;
      if (under(p + (kTap * sigma) * (static_cast<float>(a) * f.u + static_cast<float>(b) * f.v))) sum += w;
    }
  return sum / weight;
}

Eigen::Vector2f InlaidPrint::reflectance(const Eigen::Vector3f& p, std::size_t triangle) const noexcept {
  if (triangle >= frames_.size() || inlay_bvh_.closest_point(p).distance > reach_) return {1.f, 1.f};
  const Frame& f = frames_[triangle];
  const float ir = covered_share(p, f, static_cast<float>(optics_.ir_blur_mm));
  const float visible = covered_share(p, f, static_cast<float>(optics_.visible_blur_mm));
  return {1.f - ir * static_cast<float>(1 - optics_.ir_reflectance),
          1.f - visible * static_cast<float>(1 - optics_.visible_reflectance)};
}

Result<DualBodies> read_dual_bodies(const std::string& white_path) {
  static constexpr std::string_view kWhite = "_white.stl";
  if (white_path.size() <= kWhite.size() ||
      white_path.compare(white_path.size() - kWhite.size(), kWhite.size(), kWhite) != 0)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: an STL has no colours; give the dual-extrusion pair's white body, NAME_white.stl "
                         "(fabmark export --printer dual-fdm), with NAME_inlays.stl beside it",
                         white_path.c_str());
  const std::string inlays_path = white_path.substr(0, white_path.size() - kWhite.size()) + "_inlays.stl";
  auto white = geometry::read_mesh(white_path);
  if (!white) return white.status();
  auto inlays = geometry::read_mesh(inlays_path);
  if (!inlays)
    return Status::error(ErrorCode::invalid_argument, "%s needs its inlays beside it: %s", white_path.c_str(),
                         inlays.status().c_str());
  // The white body is the object's surface plus the inlays' shells reversed (the
  // cavities): a triangle whose three corners are inlay vertices is a cavity's.
  std::unordered_set<std::array<std::uint32_t, 3>, PositionHash> inlay_points;
  for (const auto& v : inlays->vertices) inlay_points.insert(key(v));
  DualBodies d;
  d.outer.vertices = white->vertices;
  std::size_t cavity = 0;
  for (const auto& t : white->triangles) {
    const bool in_cavity = inlay_points.contains(key(white->vertices[t[0]])) &&
                           inlay_points.contains(key(white->vertices[t[1]])) &&
                           inlay_points.contains(key(white->vertices[t[2]]));
    if (in_cavity) {
      ++cavity;
    } else {
      d.outer.triangles.push_back(t);
    }
  }
  if (cavity == 0 || d.outer.triangles.empty())
    return Status::error(ErrorCode::invalid_argument,
                         "%s and %s are not a dual-extrusion pair: no cavity of the white body holds an inlay",
                         white_path.c_str(), inlays_path.c_str());
  const geometry::Bvh outer(d.outer);
  double cover = 1e30;
  for (const auto& v : inlays->vertices) cover = std::min(cover, static_cast<double>(outer.closest_point(v).distance));
  if (!(cover > 1e-3) || cover > 10)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the inlays lie %.4f mm under the surface; a cover of 0.001 to 10 mm was expected",
                         inlays_path.c_str(), cover);
  d.cover_mm = cover;
  d.inlays = std::move(*inlays);
  return d;
}

}  // namespace fabmark::sim
