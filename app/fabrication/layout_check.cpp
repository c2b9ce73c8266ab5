// SPDX-License-Identifier: MIT
#include "app/fabrication/layout_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "app/geometry/bvh.hpp"
#include "app/geometry/surface_sampling.hpp"
#include "app/markers/flatness.hpp"
#include "app/markers/marker_geometry.hpp"

namespace fabmark::fabrication {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string format(const char* f, auto... args) {
  char buf[320];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

// The surface under each marker: the samples within s/2 of its centre.
void measure_flatness(const geometry::TriangleMesh& mesh, const markers::MarkerLayout& layout,
                      std::vector<MarkerCheck>& checks) {
  // About 16 samples per mm^2: a 2 mm marker's disk still gets some 50.
  const auto count = static_cast<std::size_t>(std::clamp(mesh.surface_area() * 16, 1e4, 2e6));
  const auto samples = geometry::sample_surface(mesh, count, 7);
  for (std::size_t m = 0; m < layout.markers.size(); ++m) {
    const auto& mk = layout.markers[m];
    const Eigen::Vector3f c = mk.centre.cast<float>(), n = mk.normal.cast<float>();
    const auto r = static_cast<float>(markers::kRingOuter * mk.size);
    double deviation = 0, spread = 0;
    for (const auto& q : samples) {
      // The spread placement's neighbourhood (markers/flatness.hpp): within s/2.
      const Eigen::Vector3f rel = q.position - c;
      if (rel.squaredNorm() > r * r) continue;
      const float h = rel.dot(n);
      deviation = std::max(deviation, static_cast<double>(std::abs(h)));
      spread = std::max(spread, std::acos(std::clamp(static_cast<double>(q.normal.dot(n)), -1.0, 1.0)) * kDeg);
    }
    checks[m].plane_deviation_mm = deviation;
    checks[m].normal_spread_deg = spread;
  }
}

}  // namespace

Result<LayoutCheck> check_layout(const geometry::TriangleMesh& mesh, const markers::MarkerLayout& layout,
                                 const ExportOptions& options, const std::string& name) {
  const char* file = name.c_str();
  if (layout.markers.empty()) {
    return Status::error(ErrorCode::invalid_argument, "%s: markers: expected at least one marker", file);
  }
  LayoutCheck out;
  out.markers.resize(layout.markers.size());
  const geometry::Bvh bvh(mesh);
  for (std::size_t m = 0; m < layout.markers.size(); ++m) {
    const auto& mk = layout.markers[m];
    auto& c = out.markers[m];
    c.size_mm = mk.size;
    if (!std::isfinite(mk.size) || mk.size < options.min_size_mm || mk.size > options.max_size_mm) {
      return Status::error(ErrorCode::out_of_range, "%s: markers[%zu].size = %g mm: expected %g to %g mm", file, m,
                           mk.size, options.min_size_mm, options.max_size_mm);
    }
    const auto hit = bvh.closest_point(mk.centre.cast<float>());
    c.surface_distance_mm = hit.distance;
    if (hit.distance > kMaxSurfaceDistanceMm) {
      return Status::error(ErrorCode::invalid_argument,
                           "%s: markers[%zu].centre (%.2f %.2f %.2f) is %.2f mm off the surface of %s; expected on it "
                           "(within %.1f mm)",
                           file, m, mk.centre.x(), mk.centre.y(), mk.centre.z(), hit.distance, layout.mesh.c_str(),
                           kMaxSurfaceDistanceMm);
    }
    const double cosine =
        std::clamp(static_cast<double>(mesh.face_normal(hit.triangle).dot(mk.normal.cast<float>())), -1.0, 1.0);
    c.normal_angle_deg = std::acos(cosine) * kDeg;
    if (cosine <= 0) {
      return Status::error(ErrorCode::invalid_argument,
                           "%s: markers[%zu].normal is %.0f degrees from the surface's outward normal; expected the "
                           "outward side",
                           file, m, c.normal_angle_deg);
    }
    c.smallest_feature_mm = (markers::kRingInner - markers::kCheckerRadius) * mk.size;
  }
  // Rings that touch would merge into one contour and neither marker would be found.
  for (std::size_t i = 0; i < layout.markers.size(); ++i) {
    for (std::size_t j = i + 1; j < layout.markers.size(); ++j) {
      const auto& a = layout.markers[i];
      const auto& b = layout.markers[j];
      const double d = (a.centre - b.centre).norm();
      const double need = markers::kRingOuter * (a.size + b.size);
      if (d < need) {
        return Status::error(
            ErrorCode::invalid_argument,
            "%s: markers[%zu] and markers[%zu] overlap: centres %.2f mm apart, their rings need %.2f mm", file, i, j, d,
            need);
      }
    }
  }
  measure_flatness(mesh, layout, out.markers);

  const markers::FlatnessConfig flat;
  const double resolution = options.resolution_mm();
  out.smallest_feature_mm = 1e30;
  for (std::size_t m = 0; m < out.markers.size(); ++m) {
    const auto& c = out.markers[m];
    const int mi = static_cast<int>(m);
    out.smallest_feature_mm = std::min(out.smallest_feature_mm, c.smallest_feature_mm);
    // A feature needs two printed dots to survive (sampling theorem).
    if (c.smallest_feature_mm < 2 * resolution) {
      out.warnings.push_back({mi, format("marker %zu: its finest part (%.3f mm) is under two printer dots (%.3f mm); "
                                         "the gap between checker and ring may close",
                                         m, c.smallest_feature_mm, 2 * resolution)});
    }
    // The spread placement's flatness test (markers/flatness.hpp).
    if (c.plane_deviation_mm > flat.flatness * c.size_mm) {
      out.warnings.push_back(
          {mi, format("marker %zu: the surface under it leaves its plane by %.2f mm (limit %.2f mm "
                      "= %.0f%% of %.1f mm): too curved for its size",
                      m, c.plane_deviation_mm, flat.flatness * c.size_mm, flat.flatness * 100, c.size_mm)});
    }
    if (c.normal_spread_deg > flat.max_normal_angle * kDeg) {
      out.warnings.push_back({mi, format("marker %zu: the surface normal under it turns by %.0f degrees (limit %.0f): "
                                         "it lies over a crease",
                                         m, c.normal_spread_deg, flat.max_normal_angle * kDeg)});
    }
  }
  return out;
}

}  // namespace fabmark::fabrication
