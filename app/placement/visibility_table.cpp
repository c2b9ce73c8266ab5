// SPDX-License-Identifier: MIT
#include "app/placement/visibility_table.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

namespace fabmark::placement {
MarkerView view_marker(const geometry::PinholeCamera& camera, const geometry::RigidTransform& model_to_camera,
                       const markers::MarkerPlacement& marker, const geometry::Bvh& bvh, double margin_px) {
  MarkerView view;
  const Eigen::Vector3d p = model_to_camera.apply(marker.centre);
  view.depth_mm = p.z();
  view.focal_px = 0.5 * (camera.fx + camera.fy);
  if (p.z() <= 1) return view;
  const auto px = camera.project(p);
  if (!px) return view;
  view.px = *px;
  view.in_image = camera.contains(*px, margin_px);
  const Eigen::Vector3d n = model_to_camera.R * marker.normal;
  const double cos_tilt = -n.dot(p) / p.norm();
  view.tilt_rad = std::acos(std::clamp(cos_tilt, -1.0, 1.0));
  view.facing = cos_tilt > 0;
  if (!view.in_image || !view.facing) return view;
  // Occlusion, in model coordinates: from the camera centre to just short of the
  // marker (its own surface must not count; 1 mm covers the flatness test's
  // height and grazing rays).
  const Eigen::Vector3d centre_model = model_to_camera.inverse().t;
  const Eigen::Vector3d to_marker = marker.centre - centre_model;
  const double length = to_marker.norm();
  view.occluded =
      bvh.occluded(centre_model.cast<float>(), (to_marker / length).cast<float>(), static_cast<float>(length - 1.0));
  return view;
}

double min_detectable_size(const MarkerView& view, const DetectabilityConfig& config, bool sure) {
  const double max_tilt = sure ? config.sure_max_tilt_rad : config.max_tilt_rad;
  if (!view.in_image || !view.facing || view.occluded || view.tilt_rad > max_tilt) return -1;
  const double cos_tilt = std::cos(view.tilt_rad);
  const double minor = sure ? config.sure_min_minor_px : config.min_minor_px;
  return std::max(config.min_diameter_px * view.depth_mm / view.focal_px,
                  minor * view.depth_mm / (view.focal_px * cos_tilt));
}

VisibilityTable::VisibilityTable(const geometry::TriangleMesh& mesh, const CandidateSites& sites,
                                 std::span<const Viewpoint> views, const geometry::StereoPair& pair,
                                 const DetectabilityConfig& config, int threads)
    : sites_(sites.sites.size()), views_(views.size()), unit_(std::max(sites.size_max_mm, 1.0) / 250.0) {
  table_.assign(sites_ * views_, kNever);
  sure_.assign(sites_ * views_, kNever);
  const geometry::Bvh bvh(mesh);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t v = next++; v < views_; v = next++) {
      const geometry::RigidTransform to_left = views[v].model_to_left;
      const geometry::RigidTransform to_right = pair.right_from_left * to_left;
      for (std::size_t s = 0; s < sites_; ++s) {
        const auto& marker = sites.sites[s].marker;
        const MarkerView left = view_marker(pair.left, to_left, marker, bvh, config.margin_px);
        const MarkerView right = view_marker(pair.right, to_right, marker, bvh, config.margin_px);
        const std::size_t at = s * views_ + v;
        for (const bool sure : {false, true}) {
          const double l = min_detectable_size(left, config, sure);
          const double r = min_detectable_size(right, config, sure);
          if (l < 0 || r < 0) continue;
          const double need = std::ceil(std::max(l, r) / unit_);
          if (need < kNever) (sure ? sure_ : table_)[at] = static_cast<std::uint8_t>(need);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < std::max(1, threads); ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

std::uint8_t VisibilityTable::code(double size_mm) const noexcept {
  const double c = std::floor(size_mm / unit_ + 1e-9);
  return static_cast<std::uint8_t>(std::clamp(c, 0.0, static_cast<double>(kNever - 1)));
}

}  // namespace fabmark::placement
