// SPDX-License-Identifier: MIT
// The compensation's offline calibration done on the virtual rig, as on the
// appliance: Gray code and the five uniform projections (paper section 3.4) on a
// white plane at the rig's calibration distance, captured by the simulated RGB
// camera. Gives the camera-projector pixel map and V, E per pixel.
#pragma once

#include <string>

#include "app/compensation/colour_mixing.hpp"
#include "app/compensation/pixel_map.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/surface_buffer.hpp"

namespace fabmark::cli {

sim::SurfaceBuffer white_plane(const geometry::PinholeCamera& cam, double depth_mm);

struct Calibrated {
  compensation::PixelMap map;
  compensation::ColourMixing mixing;
};

// Writes pixel_map.bin and colour_mixing.bin to `out` (an existing folder).
Result<Calibrated> calibrate(const rig::VirtualWorld& rig, sim::RgbCapture& camera, const std::string& out);

}  // namespace fabmark::cli
