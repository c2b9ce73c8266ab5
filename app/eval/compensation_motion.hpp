// SPDX-License-Identifier: MIT
// The compensation on a moving object, with a real rig's timing (part of `fabmark
// eval compensation`): the cone circles in front of the RGB camera at a constant
// speed; every 60 Hz projector frame is drawn by the stage that ships for the pose
// the appliance's tracker measured on an IR pair exposed one period earlier,
// predicted to the frame's vblank by the loop's predictor; the RGB camera runs on
// its own clock (slower than the projector, exposures not aligned with vblanks,
// frames delivered a readout latency after the exposure), sees the object at the
// exposure's middle lit by the projector frame(s) on screen during it, and its
// frames reach the stage when the loop would take them (at the next vblank).
// Time is virtual, so the result does not depend on this machine's speed. The
// truth only scores: each capture against the target at the true pose of its
// exposure, over the object's pixels the projector reaches.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "app/eval/compensation_eval.hpp"
#include "app/rig/rig_file.hpp"
#include "platform/status.hpp"

namespace fabmark::eval {

struct MotionEvalOptions {
  double distance_mm = 850;  // the circle's centre from the RGB camera (as the static eval)
  double radius_mm = 40;     // the circle, in the plane facing the RGB camera
  double seconds = 1.5;      // per speed and memory
  double settle_s = 0.5;     // captures exposed before this are not scored (the loop converging)
  double camera_interval_s = 1.0 / 30;
  double camera_exposure_s = 1.0 / 60;
  double camera_phase_s = 0.0047;  // first exposure after the first vblank: not aligned
  double camera_latency_s = 0.025;
  std::uint64_t seed = 1;
  std::function<void(const std::string&)> log;
};

struct MotionResult {
  double speed_mm_s = 0;
  // Mean |capture - target| (0-255, mean of R, G, B) over the captures scored, per
  // way of keeping A (kMemoryWays order; negative: not run).
  std::array<double, kMemoryWays> error{-1, -1, -1, -1};
  // The same against the target blurred by the object's motion over the RGB
  // camera's exposure, as the camera would capture a perfect projection: what is
  // left is the projection's error, not the measuring camera's blur (at 0.25 m/s
  // the object crosses 17 RGB pixels in a 16.7 ms exposure).
  std::array<double, kMemoryWays> error_blurred_target{-1, -1, -1, -1};
  int captures = 0;             // scored per way
  double pose_error_mm = 0;     // the projected (predicted) pose against the truth at its vblank, mean of the markers
  double tracked_fraction = 0;  // IR pairs the tracker found the pose in
};

// Each speed (mm/s; 0 = standing still), for the ways in `ways` (indices into kMemoryWays).
Result<std::vector<MotionResult>> evaluate_motion(const rig::RigFile& rig, const std::string& rig_name,
                                                  const std::vector<double>& speeds_mm_s,
                                                  const std::vector<std::size_t>& ways,
                                                  const MotionEvalOptions& options);

}  // namespace fabmark::eval
