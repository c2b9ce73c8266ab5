// SPDX-License-Identifier: MIT
// A tracked pose scored against the simulator's truth, the one rule every pose
// evaluation (`fabmark eval pose`, `fabmark eval scenes`) counts by. The truth is
// read here, on the scoring side, never by the tracker. A pose is wrong when
//   - a marker the IR-left camera sees lands more than kWrongPoseMm from where the
//     truth has it (5 mm: about one marker radius of the 8-14 mm printed discs, so
//     the projected texture would visibly slide off the object), or
//   - the fit used a marker that neither camera sees (an identification that
//     happens to fit, which the next viewpoint would betray).
#pragma once

#include <span>

#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"
#include "app/markers/layout.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::eval {

inline constexpr double kWrongPoseMm = 5.0;

struct PoseVerdict {
  double worst_mm = 0;  // over the markers IR-left sees
  double mean_mm = 0;   // the same, their mean (0 when none is seen)
  int seen = 0;         // markers IR-left sees
  bool unseen_used = false;
  bool wrong = false;
};

// `pose`: model -> IR-left as the tracker found it; `used`: the layout indices of
// the markers the fit used (Registration::markers_used()).
PoseVerdict judge_pose(const geometry::RigidTransform& pose, const markers::MarkerLayout& layout,
                       const sim::GroundTruth& truth, std::span<const int> used);

// The markers a tracker can be asked to use (the issues' criterion): visible in
// both IR images and facing each camera within `facing_deg` (60 by default), for
// the object at `pose` (model -> IR-left) with `truth` its ground truth.
inline constexpr double kFacingDeg = 60.0;
int markers_facing_both(const geometry::StereoPair& ir, const markers::MarkerLayout& layout,
                        const geometry::RigidTransform& pose, const sim::GroundTruth& truth,
                        double facing_deg = kFacingDeg);

}  // namespace fabmark::eval
