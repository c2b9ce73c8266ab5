// SPDX-License-Identifier: MIT
// Closed-form start for calibration, after Zhang, "A Flexible New Technique for
// Camera Calibration", IEEE TPAMI 22(11), 2000: intrinsics from the image of
// the absolute conic B = K^-T K^-1 constrained by each view's homography
// (section 3.1, eqs. (3)-(4), (8)-(9), Appendix B), and each view's pose from
// its homography and K (eq. (14), Appendix C). Lens distortion starts at zero.
#pragma once

#include <Eigen/Core>
#include <span>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

// fx fy cx cy (zero skew, as OpenCV's calibrateCamera) from homographies that
// map board (x, y) to pixels, for an image of `width` x `height`. Fails with
// a message when the views cannot determine K: fewer than three, or all board
// planes (nearly) parallel to each other, e.g. all fronto-parallel.
Result<geometry::PinholeCamera> closed_form_intrinsics(std::span<const Eigen::Matrix3d> homographies, int width,
                                                       int height);

// Board -> camera pose from H = s K [r1 r2 t]; the board is put in front of the
// camera and R is the nearest rotation to [r1 r2 r1 x r2] (Frobenius norm).
geometry::RigidTransform pose_from_homography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& H);

}  // namespace fabmark::calibration
