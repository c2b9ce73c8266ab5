// SPDX-License-Identifier: MIT
// Plane-to-image homography by the normalised direct linear transform
// (Hartley & Zisserman, Multiple View Geometry, 2nd ed., Algorithm 4.2): both
// point sets are moved to their centroid and scaled to mean distance sqrt(2)
// before the SVD, which keeps the 2n x 9 system well conditioned for pixel
// coordinates, then the normalisation is undone (H = T'^-1 H~ T).
#pragma once

#include <Eigen/Core>
#include <span>

#include "platform/status.hpp"

namespace fabmark::calibration {

// H with dst ~ H [src; 1], scaled so that H(2, 2) = 1 when it is not ~0.
// Needs at least four points, no three of them collinear.
Result<Eigen::Matrix3d> fit_homography(std::span<const Eigen::Vector2d> src, std::span<const Eigen::Vector2d> dst);

}  // namespace fabmark::calibration
