// SPDX-License-Identifier: MIT
// A projection stage that paints a cross-hair on every marker of the layout at the
// estimated pose (the paper's second evaluation, section 4.2: projected cross-hairs
// against printed markers), on black. The projector shares the RGB camera's
// optical centre; its frame is `projector_from_left` (mm). Draws straight into the
// XRGB8888 back buffer: no allocation. With several objects, each shown object's
// markers get their cross-hairs in the same frame.
#pragma once

#include "app/geometry/camera_model.hpp"
#include "app/markers/layout.hpp"
#include "app/pipeline/stages.hpp"

#include <array>
#include <span>

namespace fabmark::pipeline {

class CrosshairStage final : public ProjectionStage {
 public:
  CrosshairStage(const geometry::PinholeCamera& projector, const geometry::RigidTransform& projector_from_left,
                 const markers::MarkerLayout& layout, int arm_px = 12);
  // Several objects: layouts[k] is object k's (each must outlive the stage).
  CrosshairStage(const geometry::PinholeCamera& projector, const geometry::RigidTransform& projector_from_left,
                 std::span<const markers::MarkerLayout> layouts, int arm_px = 12);
  void project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) override;
  void project_objects(std::span<const PoseSample> poses, bool neutral, const hal::BackBuffer& out) override;
  void observe(const hal::FrameView&) override {}

 private:
  geometry::PinholeCamera projector_;
  geometry::RigidTransform projector_from_left_;
  void draw(const PoseSample& pose, const markers::MarkerLayout& layout, const hal::BackBuffer& out) const;

  std::array<const markers::MarkerLayout*, kMaxObjects> layouts_{};
  std::size_t count_ = 0;
  int arm_px_;
};

}  // namespace fabmark::pipeline
