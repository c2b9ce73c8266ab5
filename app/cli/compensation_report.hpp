// SPDX-License-Identifier: MIT
// The run report's pictures of the closed loop on the virtual rig, for a newcomer
// who wants to see the markers go: side by side, what the texture should look
// like (the target), the texture projected as it is (no compensation: the markers
// show through it) and the appliance's last RGB frame (compensated: the markers
// diminished), cropped to the object; and the compensation error per RGB frame.
// The middle picture is made for the report only, after the loop: the virtual
// projector shows the appliance's own target through the measured pixel map onto
// the world at the object's pose then (what the eval calls uncompensated).
#pragma once

#include <string>

#include "app/eval/virtual_appliance.hpp"
#include "platform/status.hpp"

namespace fabmark::cli {

struct CompensationPictures {
  // Mean |capture - target| (0-255, mean of R, G, B) over the object's pixels in
  // the report's crop: the texture projected as is, and compensated.
  double uncompensated_error = -1;
  double compensated_error = -1;
};

// Writes compensation.png (the three pictures side by side) and
// compensation_error.png (the curve, at `camera_rate_hz` frames a second) into
// `dir`. Needs the appliance's compensation (v.compensation() != nullptr).
Result<CompensationPictures> write_compensation_report(const std::string& dir, eval::VirtualAppliance& v,
                                                       double camera_rate_hz);

}  // namespace fabmark::cli
