// SPDX-License-Identifier: MIT
// Test fixtures for the compensation: a coaxial RGB camera and projector whose
// pixel grids differ (so the pixel map is not the identity), a colour-mixing matrix
// with cross-talk, and flat surfaces facing the rig with a chosen albedo pattern.
#pragma once

#include <functional>

#include "app/compensation/colour_mixing.hpp"
#include "app/compensation/pixel_map.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/rig/virtual_world.hpp"

namespace fabmark::compensation::testing {

rig::VirtualWorld synthetic_rig();

// A plane z = depth_mm in the camera frame (model frame = camera frame); albedo
// from (x, y) in mm on the plane.
render::SurfaceBuffer plane(const rig::VirtualWorld& rig, double depth_mm,
                            const std::function<float(float, float)>& albedo);

// The exact map from the cameras' geometry: camera pixel -> nearest projector pixel.
PixelMap geometric_map(const rig::VirtualWorld& rig);

// V and E as the five-colour calibration on a white plane at the rig's reference
// distance finds them in the virtual rig, without noise: per pixel, V times the
// plane's fall-off cos^3 of the ray (inverse square and foreshortening), E as is.
ColourMixing plane_mixing(const rig::VirtualWorld& rig);

}  // namespace fabmark::compensation::testing
