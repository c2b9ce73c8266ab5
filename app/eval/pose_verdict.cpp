// SPDX-License-Identifier: MIT
#include "app/eval/pose_verdict.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fabmark::eval {

PoseVerdict judge_pose(const geometry::RigidTransform& pose, const markers::MarkerLayout& layout,
                       const sim::GroundTruth& truth, std::span<const int> used) {
  PoseVerdict v;
  double sum = 0;
  const std::size_t n = std::min(layout.markers.size(), truth.markers.size());
  for (std::size_t m = 0; m < n; ++m) {
    if (!truth.markers[m].left_visible) continue;
    const double d = (pose.apply(layout.markers[m].centre) - truth.markers[m].centre_left).norm();
    sum += d;
    v.worst_mm = std::max(v.worst_mm, d);
    ++v.seen;
  }
  if (v.seen > 0) v.mean_mm = sum / v.seen;
  for (const int i : used) {
    // An index the truth does not know is a marker nobody sees.
    if (i < 0 || static_cast<std::size_t>(i) >= truth.markers.size()) {
      v.unseen_used = true;
      continue;
    }
    const auto& t = truth.markers[static_cast<std::size_t>(i)];
    v.unseen_used = v.unseen_used || (!t.left_visible && !t.right_visible);
  }
  v.wrong = v.worst_mm > kWrongPoseMm || v.unseen_used;
  return v;
}

int markers_facing_both(const geometry::StereoPair& ir, const markers::MarkerLayout& layout,
                        const geometry::RigidTransform& pose, const sim::GroundTruth& truth, double facing_deg) {
  const Eigen::Vector3d right_centre = -(ir.right_from_left.R.transpose() * ir.right_from_left.t);
  const double cos_max = std::cos(facing_deg * std::numbers::pi / 180);
  int n = 0;
  const std::size_t count = std::min(layout.markers.size(), truth.markers.size());
  for (std::size_t i = 0; i < count; ++i) {
    const auto& t = truth.markers[i];
    if (!t.left_visible || !t.right_visible) continue;
    const Eigen::Vector3d normal = pose.R * layout.markers[i].normal;
    const Eigen::Vector3d X = t.centre_left;
    const bool left_ok = normal.dot(-X.normalized()) >= cos_max;
    const bool right_ok = normal.dot((right_centre - X).normalized()) >= cos_max;
    n += left_ok && right_ok ? 1 : 0;
  }
  return n;
}

}  // namespace fabmark::eval
