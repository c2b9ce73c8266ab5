// SPDX-License-Identifier: MIT
// The rig the pipeline sees: two IR cameras, an RGB camera coaxial with the
// projector, the IR strobe, the projector. Non-owning: whoever chose the concrete
// rig (app/cli, a test) owns the devices and outlives the Rig.
#pragma once

#include "hal/camera.hpp"
#include "hal/projector.hpp"
#include "hal/strobe.hpp"

namespace fabmark::hal {

struct Rig {
  Camera* ir_left = nullptr;
  Camera* ir_right = nullptr;
  Camera* rgb = nullptr;
  Strobe* ir = nullptr;
  Projector* out = nullptr;

  [[nodiscard]] bool complete() const noexcept {
    return ir_left != nullptr && ir_right != nullptr && rgb != nullptr && ir != nullptr && out != nullptr;
  }
};

}  // namespace fabmark::hal
