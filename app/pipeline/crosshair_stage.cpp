// SPDX-License-Identifier: MIT
#include "app/pipeline/crosshair_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fabmark::pipeline {

CrosshairStage::CrosshairStage(const geometry::PinholeCamera& projector,
                               const geometry::RigidTransform& projector_from_left, const markers::MarkerLayout& layout,
                               int arm_px)
    : CrosshairStage(projector, projector_from_left, std::span(&layout, 1), arm_px) {}

CrosshairStage::CrosshairStage(const geometry::PinholeCamera& projector,
                               const geometry::RigidTransform& projector_from_left,
                               std::span<const markers::MarkerLayout> layouts, int arm_px)
    : projector_(projector), projector_from_left_(projector_from_left), arm_px_(arm_px) {
  count_ = std::min(layouts.size(), kMaxObjects);
  for (std::size_t k = 0; k < count_; ++k) layouts_[k] = &layouts[k];
}

void CrosshairStage::project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) {
  project_objects(std::span(&pose, 1), neutral, out);
}

void CrosshairStage::project_objects(std::span<const PoseSample> poses, bool neutral, const hal::BackBuffer& out) {
  // Double buffering: this buffer holds a frame two presents old; clear it all
  // (a memset of 4 MB is cheaper than tracking both buffers' dirty rows).
  for (int y = 0; y < out.height; ++y) std::memset(out.line(y), 0, static_cast<std::size_t>(out.width) * 4);
  if (neutral) return;
  for (std::size_t k = 0; k < poses.size() && k < count_; ++k) {
    if (poses[k].state == TrackState::tracking || poses[k].state == TrackState::held) draw(poses[k], *layouts_[k], out);
  }
}

void CrosshairStage::draw(const PoseSample& pose, const markers::MarkerLayout& layout,
                          const hal::BackBuffer& out) const {
  const geometry::RigidTransform to_projector = projector_from_left_ * pose.pose();
  auto put = [&out](int x, int y) {
    if (x < 0 || y < 0 || x >= out.width || y >= out.height) return;
    std::byte* p = out.line(y) + static_cast<std::ptrdiff_t>(x) * 4;
    p[0] = p[1] = p[2] = std::byte{255};  // XRGB8888: B, G, R, X
  };
  for (const auto& m : layout.markers) {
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
