// SPDX-License-Identifier: MIT
#include "app/pipeline/registration_stage.hpp"

#include "app/pipeline/frame_convert.hpp"

namespace fabmark::pipeline {

RegistrationStage::RegistrationStage(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                                     const registration::RegistrationConfig& config)
    : registration_(pair, layout, config),
      left8_(pair.left.height, pair.left.width, CV_8UC1),
      right8_(pair.right.height, pair.right.width, CV_8UC1) {}

PoseSample RegistrationStage::track(const FramePair& frames) {
  const cv::Mat left = to_grey8(frames.left, left8_);
  const cv::Mat right = to_grey8(frames.right, right8_);
  const registration::PoseEstimate& e = registration_.process(left, right);
  PoseSample s;
  s.exposure_ns = frames.left.exposure_start_ns;
  switch (e.status) {
    case registration::PoseStatus::ok: s.state = TrackState::tracking; break;
    case registration::PoseStatus::ambiguous: s.state = TrackState::ambiguous; break;
    case registration::PoseStatus::not_found: s.state = TrackState::lost; break;
    case registration::PoseStatus::uncertain: s.state = TrackState::uncertain; break;
  }
  if (s.state == TrackState::tracking) s.set_pose(e.pose);
  s.markers = static_cast<int>(registration_.markers_used().size());
  s.reprojection_px = e.reprojection_px;
  return s;
}

}  // namespace fabmark::pipeline
