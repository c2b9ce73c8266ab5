// SPDX-License-Identifier: MIT
#include "app/eval/pose_verdict.hpp"

#include <algorithm>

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

}  // namespace fabmark::eval
