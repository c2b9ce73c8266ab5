// SPDX-License-Identifier: MIT
#include "app/pipeline/registration_stage.hpp"

namespace fabmark::pipeline {

RegistrationStage::RegistrationStage(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                                     const registration::RegistrationConfig& config)
    : registration_(pair, layout, config),
      left8_(pair.left.height, pair.left.width, CV_8UC1),
      right8_(pair.right.height, pair.right.width, CV_8UC1) {}

cv::Mat RegistrationStage::as_grey8(const hal::FrameView& f, cv::Mat& scratch) const {
  // cv::Mat headers over the driver's buffer: no pixel is copied for 8-bit frames.
  void* data = const_cast<std::byte*>(f.pixels.data());  // read-only use; cv::Mat has no const view
  if (f.format == hal::PixelFormat::grey) return {f.height, f.width, CV_8UC1, data, static_cast<std::size_t>(f.stride)};
  const cv::Mat wide(f.height, f.width, CV_16UC1, data, static_cast<std::size_t>(f.stride));
  // Y10 holds 0..1023, Y16 the full 16 bits: scale both to 8 bits in place.
  wide.convertTo(scratch, CV_8UC1, f.format == hal::PixelFormat::y10 ? 255.0 / 1023.0 : 255.0 / 65535.0);
  return scratch;
}

PoseSample RegistrationStage::track(const FramePair& frames) {
  const cv::Mat left = as_grey8(frames.left, left8_);
  const cv::Mat right = as_grey8(frames.right, right8_);
  const registration::PoseEstimate& e = registration_.process(left, right);
  PoseSample s;
  s.exposure_ns = frames.left.exposure_start_ns;
  switch (e.status) {
    case registration::PoseStatus::ok: s.state = TrackState::tracking; break;
    case registration::PoseStatus::ambiguous: s.state = TrackState::ambiguous; break;
    case registration::PoseStatus::not_found: s.state = TrackState::lost; break;
  }
  if (s.state == TrackState::tracking) s.set_pose(e.pose);
  s.markers = static_cast<int>(registration_.markers_used().size());
  s.reprojection_px = e.reprojection_px;
  return s;
}

}  // namespace fabmark::pipeline
