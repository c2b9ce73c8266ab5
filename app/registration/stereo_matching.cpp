// SPDX-License-Identifier: MIT
#include "app/registration/stereo_matching.hpp"

#include <algorithm>
#include <cmath>

namespace fabmark::registration {
namespace {
constexpr std::size_t kMaxDetections = 256;
}

StereoMatcher::StereoMatcher(const geometry::StereoPair& pair, const StereoConfig& config)
    : pair_(pair), config_(config) {
  for (auto* v : {&left_normalized_, &right_normalized_}) v->resize(kMaxDetections);
  for (auto* v : {&left_ok_, &right_ok_, &left_used_, &right_used_}) v->resize(kMaxDetections);
  candidates_.reserve(kMaxDetections * 8);
  points_.reserve(static_cast<std::size_t>(config_.max_points));
}

std::span<const StereoMarker> StereoMatcher::match(std::span<const markers::MarkerDetection> left,
                                                   std::span<const markers::MarkerDetection> right) {
  points_.clear();
  candidates_.clear();
  const std::size_t nl = std::min(left.size(), kMaxDetections), nr = std::min(right.size(), kMaxDetections);
  for (std::size_t i = 0; i < nl; ++i) {
    const auto n = pair_.left.pixel_to_normalized(left[i].centre);
    left_ok_[i] = n.has_value();
    left_used_[i] = 0;
    if (n) left_normalized_[i] = *n;
  }
  for (std::size_t j = 0; j < nr; ++j) {
    const auto n = pair_.right.pixel_to_normalized(right[j].centre);
    right_ok_[j] = n.has_value();
    right_used_[j] = 0;
    if (n) right_normalized_[j] = *n;
  }
  for (std::size_t i = 0; i < nl; ++i) {
    if (!left_ok_[i]) continue;
    for (std::size_t j = 0; j < nr; ++j) {
      if (!right_ok_[j]) continue;
      const double e = geometry::epipolar_distance_px(pair_, left_normalized_[i], right_normalized_[j]);
      if (e > config_.epipolar_tolerance_px) continue;
      const double ratio = left[i].diameter_px / std::max(1e-9, right[j].diameter_px);
      if (ratio > config_.max_diameter_ratio || ratio < 1.0 / config_.max_diameter_ratio) continue;
      if (candidates_.size() == candidates_.capacity()) break;
      // Size mismatch in units of the tolerance: log-ratio 0.1 costs as much as 1 px.
      candidates_.push_back({e + 10.0 * std::abs(std::log(ratio)), static_cast<int>(i), static_cast<int>(j)});
    }
  }
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    return a.cost < b.cost || (a.cost == b.cost && (a.left < b.left || (a.left == b.left && a.right < b.right)));
  });
  for (const Candidate& c : candidates_) {
    const auto li = static_cast<std::size_t>(c.left), rj = static_cast<std::size_t>(c.right);
    if (left_used_[li] || right_used_[rj]) continue;
    const auto tri = geometry::triangulate(pair_, left[li].centre, right[rj].centre);
    if (!tri) continue;
    const double z = tri->point_left.z();
    if (z < config_.min_depth_mm || z > config_.max_depth_mm) continue;
    if (config_.marker_size_max_mm > 0) {
      const double zl = pair_.left.fx / std::max(1e-9, left[li].diameter_px);
      const double zr = pair_.right.fx / std::max(1e-9, right[rj].diameter_px);
      const double z_right = pair_.right_from_left.apply(tri->point_left).z();
      const double lo = 0.5 * config_.marker_size_min_mm, hi = 1.3 * config_.marker_size_max_mm;
      if (z < lo * zl || z > hi * zl || z_right < lo * zr || z_right > hi * zr) continue;
    }
    if (tri->reprojection_px > config_.max_reprojection_px) continue;
    left_used_[li] = right_used_[rj] = 1;
    if (points_.size() == points_.capacity()) break;
    points_.push_back({tri->point_left, left[li].centre, right[rj].centre, tri->reprojection_px, c.left, c.right});
  }
  return points_;
}

}  // namespace fabmark::registration
