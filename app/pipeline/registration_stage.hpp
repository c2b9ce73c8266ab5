// SPDX-License-Identifier: MIT
// The loop's track stage on top of registration::Registration: wraps the IR
// frames as images without copying (GREY) or converts into a preallocated
// buffer (frame_convert.hpp), runs detection, stereo, identification and pose, and turns
// the estimate into a PoseSample.
#pragma once

#include <opencv2/core.hpp>

#include "app/pipeline/stages.hpp"
#include "app/registration/objects_registration.hpp"
#include "app/registration/registration.hpp"

namespace fabmark::pipeline {

class RegistrationStage final : public PoseStage {
 public:
  RegistrationStage(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                    const registration::RegistrationConfig& config = {});
  PoseSample track(const FramePair& frames) override;
  [[nodiscard]] const registration::Registration& registration() const noexcept { return registration_; }

 private:
  registration::Registration registration_;
  cv::Mat left8_, right8_;
};

// Several objects, each with its own layout (registration::ObjectsRegistration:
// one detection per pair, each ring given to one object at most). track() is the
// first object's pose; track_objects() every object's.
class ObjectsRegistrationStage final : public PoseStage {
 public:
  ObjectsRegistrationStage(const geometry::StereoPair& pair, std::span<const markers::MarkerLayout> layouts,
                           const registration::RegistrationConfig& config = {});
  PoseSample track(const FramePair& frames) override;
  [[nodiscard]] std::size_t objects() const noexcept override { return registration_.size(); }
  void track_objects(const FramePair& frames, std::span<PoseSample> out) override;
  [[nodiscard]] const registration::ObjectsRegistration& registration() const noexcept { return registration_; }

 private:
  registration::ObjectsRegistration registration_;
  cv::Mat left8_, right8_;
};

// The loop's view of one estimate: its state, pose and support.
PoseSample pose_sample(const registration::PoseEstimate& e, std::size_t markers_used, MonoNs exposure_ns) noexcept;

}  // namespace fabmark::pipeline
