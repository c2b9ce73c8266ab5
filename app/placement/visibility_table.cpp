// SPDX-License-Identifier: MIT
#include "app/placement/visibility_table.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "app/geometry/bvh.hpp"

namespace fabmark::placement {
namespace {

// The smallest detectable marker size at a site for one camera (mm), or a
// negative number when the camera cannot see the site at all.
double camera_min_size(const geometry::PinholeCamera& camera, const geometry::RigidTransform& model_to_camera,
                       const Eigen::Vector3d& camera_centre_model, const CandidateSite& site, const geometry::Bvh& bvh,
                       const DetectabilityConfig& config) {
  const Eigen::Vector3d p = model_to_camera.apply(site.marker.centre);
  if (p.z() <= 1) return -1;
  const auto px = camera.project(p);
  if (!px || !camera.contains(*px, config.margin_px)) return -1;
  const Eigen::Vector3d n = model_to_camera.R * site.marker.normal;
  const double distance = p.norm();
  const double cos_tilt = -n.dot(p) / distance;
  if (cos_tilt < std::cos(config.max_tilt_rad)) return -1;
  // Occlusion: from the camera to just short of the marker (the marker's own face
  // must not count, hence the 0.5 mm).
  const Eigen::Vector3d to_marker = site.marker.centre - camera_centre_model;
  const double length = to_marker.norm();
  if (bvh.occluded(camera_centre_model.cast<float>(), (to_marker / length).cast<float>(),
                   static_cast<float>(length - 0.5)))
    return -1;
  const double f = 0.5 * (camera.fx + camera.fy);
  return std::max(config.min_diameter_px * p.z() / f, config.min_minor_px * p.z() / (f * cos_tilt));
}

}  // namespace

VisibilityTable::VisibilityTable(const geometry::TriangleMesh& mesh, const CandidateSites& sites,
                                 std::span<const Viewpoint> views, const geometry::StereoPair& pair,
                                 const DetectabilityConfig& config, int threads)
    : sites_(sites.sites.size()), views_(views.size()), unit_(std::max(sites.size_max_mm, 1.0) / 250.0) {
  table_.assign(sites_ * views_, kNever);
  const geometry::Bvh bvh(mesh);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t v = next++; v < views_; v = next++) {
      const geometry::RigidTransform to_left = views[v].model_to_left;
      const geometry::RigidTransform to_right = pair.right_from_left * to_left;
      const Eigen::Vector3d left_centre = to_left.inverse().t;
      const Eigen::Vector3d right_centre = to_right.inverse().t;
      for (std::size_t s = 0; s < sites_; ++s) {
        const auto& site = sites.sites[s];
        const double l = camera_min_size(pair.left, to_left, left_centre, site, bvh, config);
        if (l < 0) continue;
        const double r = camera_min_size(pair.right, to_right, right_centre, site, bvh, config);
        if (r < 0) continue;
        const double need = std::ceil(std::max(l, r) / unit_);
        if (need < kNever) table_[s * views_ + v] = static_cast<std::uint8_t>(need);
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
