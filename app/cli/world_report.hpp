// SPDX-License-Identifier: MIT
// The virtual world a run saw, as the JSON object `fabmark run --json` reports under
// "world": the object's motion and each effect of a real rig (app/sim/README.md),
// whether it was on and its main values.
#pragma once

#include <string>

#include "app/rig/virtual_world.hpp"
#include "app/sim/trajectory.hpp"

namespace fabmark::cli {

// `ir_motion_blurred`: whether the IR cameras rendered the motion over their
// exposure (they do when they expose along the trajectory, VirtualRig::set_exposure).
// `rgb_exposure_ms`: the RGB camera's exposure, over which its frames carry the
// motion (0: no RGB camera in the run).
std::string world_json(const rig::VirtualWorld& w, const sim::Trajectory& trajectory, bool ir_motion_blurred,
                       double rgb_exposure_ms);

}  // namespace fabmark::cli
