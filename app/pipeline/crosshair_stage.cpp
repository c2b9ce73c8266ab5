// SPDX-License-Identifier: MIT
#include "app/pipeline/crosshair_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fabmark::pipeline {

CrosshairStage::CrosshairStage(const geometry::PinholeCamera& projector,
                               const geometry::RigidTransform& projector_from_left, const markers::MarkerLayout& layout,
                               int arm_px)
    : projector_(projector), projector_from_left_(projector_from_left), layout_(layout), arm_px_(arm_px) {}

void CrosshairStage::project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) {
  // Double buffering: this buffer holds a frame two presents old; clear it all
  // (a memset of 4 MB is cheaper than tracking both buffers' dirty rows).
  for (int y = 0; y < out.height; ++y) std::memset(out.line(y), 0, static_cast<std::size_t>(out.width) * 4);
  if (neutral || (pose.state != TrackState::tracking && pose.state != TrackState::held)) return;
  const geometry::RigidTransform to_projector = projector_from_left_ * pose.pose();
  auto put = [&out](int x, int y) {
    if (x < 0 || y < 0 || x >= out.width || y >= out.height) return;
    std::byte* p = out.line(y) + static_cast<std::ptrdiff_t>(x) * 4;
    p[0] = p[1] = p[2] = std::byte{255};  // XRGB8888: B, G, R, X
  };
  for (const auto& m : layout_.markers) {
    const Eigen::Vector3d x = to_projector.apply(m.centre);
    const Eigen::Vector3d n = to_projector.R * m.normal;
    if (n.dot(x) >= 0) continue;  // faces away from the projector
    const auto px = projector_.project(x);
    if (!px) continue;
    const int cx = static_cast<int>(std::lround(px->x())), cy = static_cast<int>(std::lround(px->y()));
    for (int d = -arm_px_; d <= arm_px_; ++d) {
      put(cx + d, cy);
      put(cx, cy + d);
    }
  }
}

}  // namespace fabmark::pipeline
