// SPDX-License-Identifier: MIT
#include "app/pipeline/registration_stage.hpp"

#include "app/pipeline/frame_convert.hpp"

#include <algorithm>
#include <array>

namespace fabmark::pipeline {

RegistrationStage::RegistrationStage(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                                     const registration::RegistrationConfig& config)
    : registration_(pair, layout, config),
      left8_(pair.left.height, pair.left.width, CV_8UC1),
      right8_(pair.right.height, pair.right.width, CV_8UC1) {}

PoseSample pose_sample(const registration::PoseEstimate& e, std::size_t markers_used, MonoNs exposure_ns) noexcept {
  PoseSample s;
  s.exposure_ns = exposure_ns;
  switch (e.status) {
    case registration::PoseStatus::ok: s.state = TrackState::tracking; break;
    case registration::PoseStatus::ambiguous: s.state = TrackState::ambiguous; break;
    case registration::PoseStatus::not_found: s.state = TrackState::lost; break;
    case registration::PoseStatus::uncertain: s.state = TrackState::uncertain; break;
  }
  if (s.state == TrackState::tracking) s.set_pose(e.pose);
  s.markers = static_cast<int>(markers_used);
  s.reprojection_px = e.reprojection_px;
  return s;
}

PoseSample RegistrationStage::track(const FramePair& frames) {
  const cv::Mat left = to_grey8(frames.left, left8_);
  const cv::Mat right = to_grey8(frames.right, right8_);
  const registration::PoseEstimate& e = registration_.process(left, right, frames.left.exposure_start_ns);
  return pose_sample(e, registration_.markers_used().size(), frames.left.exposure_start_ns);
}

ObjectsRegistrationStage::ObjectsRegistrationStage(const geometry::StereoPair& pair,
                                                   std::span<const markers::MarkerLayout> layouts,
                                                   const registration::RegistrationConfig& config)
    : registration_(pair, layouts.first(std::min(layouts.size(), kMaxObjects)), config),
      left8_(pair.left.height, pair.left.width, CV_8UC1),
      right8_(pair.right.height, pair.right.width, CV_8UC1) {}

void ObjectsRegistrationStage::track_objects(const FramePair& frames, std::span<PoseSample> out) {
  const cv::Mat left = to_grey8(frames.left, left8_);
  const cv::Mat right = to_grey8(frames.right, right8_);
  const auto estimates = registration_.process(left, right, frames.left.exposure_start_ns);
  for (std::size_t k = 0; k < estimates.size() && k < out.size(); ++k)
    out[k] = pose_sample(estimates[k], registration_.markers_used(k).size(), frames.left.exposure_start_ns);
}

PoseSample ObjectsRegistrationStage::track(const FramePair& frames) {
  std::array<PoseSample, kMaxObjects> all{};
  track_objects(frames, all);
  return all[0];
}

}  // namespace fabmark::pipeline
