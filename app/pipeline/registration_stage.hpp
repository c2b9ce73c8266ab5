// SPDX-License-Identifier: MIT
// The loop's track stage on top of registration::Registration: wraps the IR
// frames as images without copying (GREY) or converts into a preallocated
// buffer (frame_convert.hpp), runs detection, stereo, identification and pose, and turns
// the estimate into a PoseSample.
#pragma once

#include <opencv2/core.hpp>

#include "app/pipeline/stages.hpp"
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

}  // namespace fabmark::pipeline
