// SPDX-License-Identifier: MIT
#include "app/registration/pose_steps.hpp"

#include <algorithm>

#include "app/registration/registration.hpp"

namespace fabmark::registration {

int nearest_free(std::span<const markers::MarkerDetection> detections, std::span<const char> taken,
                 const Eigen::Vector2d& p, double gate) noexcept {
  int best = -1;
  double best_d = gate;
  for (std::size_t i = 0; i < detections.size() && i < taken.size(); ++i) {
    if (taken[i]) continue;
    const double d = (detections[i].centre - p).norm();
    if (d <= best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

void readmit_markers(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                     std::span<const markers::MarkerDetection> left, std::span<const markers::MarkerDetection> right,
                     const geometry::RigidTransform& pose, double gate_px, std::span<char> taken_left,
                     std::span<char> taken_right, std::vector<MarkerObservation>& observations,
                     std::vector<int>& observed_marker) {
  for (std::size_t i = 0; i < layout.markers.size(); ++i) {
    const auto& mk = layout.markers[i];
    const Eigen::Vector3d Xl = pose.apply(mk.centre);
    if ((pose.R * mk.normal).dot(Xl) >= 0) continue;
    const auto pl = pair.left.project(Xl);
    const auto pr = pair.right.project(pair.right_from_left.apply(Xl));
    const int a = pl ? nearest_free(left, taken_left, *pl, gate_px) : -1;
    const int b = pr ? nearest_free(right, taken_right, *pr, gate_px) : -1;
    if (a < 0 && b < 0) continue;
    MarkerObservation o;
    o.model = mk.centre;
    if (a >= 0) o.px_left = left[static_cast<std::size_t>(a)].centre, o.has_left = true;
    if (b >= 0) o.px_right = right[static_cast<std::size_t>(b)].centre, o.has_right = true;
    if (a >= 0) taken_left[static_cast<std::size_t>(a)] = 1;
    if (b >= 0) taken_right[static_cast<std::size_t>(b)] = 1;
    observations.push_back(o);
    observed_marker.push_back(static_cast<int>(i));
  }
}

bool refine_tracked(const geometry::StereoPair& pair, const RegistrationConfig& config,
                    std::vector<MarkerObservation>& observations, std::vector<int>& observed_marker,
                    const geometry::RigidTransform& from, RefinedPose& out) {
  RefinedPose r = refine_pose(pair, observations, from);
  std::size_t kept = 0;
  int both = 0;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    MarkerObservation o = observations[k];
    const Eigen::Vector3d Xl = r.pose.apply(o.model);
    const auto pl = pair.left.project(Xl);
    const auto pr = pair.right.project(pair.right_from_left.apply(Xl));
    if (o.has_left && (!pl || (*pl - o.px_left).norm() > config.track_inlier_px)) o.has_left = false;
    if (o.has_right && (!pr || (*pr - o.px_right).norm() > config.track_inlier_px)) o.has_right = false;
    if (!o.has_left && !o.has_right) continue;
    both += o.has_left && o.has_right ? 1 : 0;
    observed_marker[kept] = observed_marker[k];
    observations[kept++] = o;
  }
  observations.resize(kept);
  observed_marker.resize(kept);
  if (both < config.track_min_markers) return false;
  out = refine_pose(pair, observations, r.pose);
  return out.rms_px <= config.track_max_rms_px;
}

void conclude_pose(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                   const RegistrationConfig& config, std::span<const MarkerObservation> observations,
                   const RefinedPose& r, PoseEstimate& out) {
  // The object reaches as far from the observed markers as its farthest marker.
  const Eigen::Vector3d centroid = observed_centroid(observations);
  double radius = 0;
  for (const auto& m : layout.markers) radius = std::max(radius, (m.centre - centroid).norm());
  out.uncertainty = pose_uncertainty(pair, observations, r.pose, config.trust_noise_px, radius);
  out.status =
      out.uncertainty.displacement_mm <= config.max_displacement_sigma_mm ? PoseStatus::ok : PoseStatus::uncertain;
  out.pose = r.pose;
  out.reprojection_px = r.left_mean_px;
  out.rms_px = r.rms_px;
}

}  // namespace fabmark::registration
