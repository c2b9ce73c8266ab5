// SPDX-License-Identifier: MIT
// A projection stage that paints a cross-hair on every marker of the layout at the
// estimated pose (the paper's second evaluation, section 4.2: projected cross-hairs
// against printed markers), on black. The projector shares the RGB camera's
// optical centre; its frame is `projector_from_left` (mm). Draws straight into the
// XRGB8888 back buffer: no allocation.
#pragma once

#include "app/geometry/camera_model.hpp"
#include "app/markers/layout.hpp"
#include "app/pipeline/stages.hpp"

namespace fabmark::pipeline {

class CrosshairStage final : public ProjectionStage {
 public:
  CrosshairStage(const geometry::PinholeCamera& projector, const geometry::RigidTransform& projector_from_left,
                 const markers::MarkerLayout& layout, int arm_px = 12);
  void project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) override;
  void observe(const hal::FrameView&) override {}

 private:
  geometry::PinholeCamera projector_;
  geometry::RigidTransform projector_from_left_;
  const markers::MarkerLayout& layout_;
  int arm_px_;
};

}  // namespace fabmark::pipeline
