// SPDX-License-Identifier: MIT
// The synthetic camera and board poses shared by the synthetic tests.
#pragma once

#include <vector>

#include "app/calibration/board.hpp"
#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "board_renderer.hpp"

namespace fabmark::calibration::testing {

inline constexpr BoardSize kSyntheticBoard{9, 6};
inline constexpr double kSyntheticSquare = 25.0;  // mm

// 640 x 480, barrel distortion of the strength of OpenCV's sample camera.
geometry::PinholeCamera synthetic_camera();
// Tilted views (20-40 degrees about different axes) covering the image,
// including boards turned by 90 and 180 degrees in their plane.
std::vector<geometry::RigidTransform> synthetic_poses();
// A renderer for synthetic_camera() (built once: it precomputes every ray),
// 4x4 jittered supersampling and 1.5 grey levels of noise.
const BoardRenderer& synthetic_renderer();

}  // namespace fabmark::calibration::testing
