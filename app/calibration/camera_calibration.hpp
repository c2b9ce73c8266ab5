// SPDX-License-Identifier: MIT
// Single-camera calibration from chessboard views (Zhang 2000): homographies,
// closed-form intrinsics and poses, then Levenberg-Marquardt on fx fy cx cy,
// k1 k2 p1 p2 k3 and every view's pose (bundle.hpp). Also the pose of a board
// in a camera whose intrinsics are already known.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "app/calibration/board.hpp"
#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

// One image's corners in detector order (board.hpp), pixels.
using BoardCorners = std::vector<Eigen::Vector2d>;

struct ViewFit {
  geometry::RigidTransform board_to_camera;
  double rms = 0;                          // sqrt(mean |e|^2) over this view's corners
  std::vector<Eigen::Vector2d> residuals;  // projected - detected, pixels, detector order
};

struct CameraCalibration {
  geometry::PinholeCamera camera;
  std::vector<ViewFit> views;  // one per input view, in input order
  double rms = 0;              // OpenCV calibrateCamera's value: sqrt(sum |e|^2 / corners)
  int iterations = 0;
};

// `square`: board square size (the unit of every translation). Needs three or
// more views whose boards are tilted differently (not all parallel planes).
Result<CameraCalibration> calibrate_camera(const std::vector<BoardCorners>& views, BoardSize size, double square,
                                           int width, int height);

// Board -> camera pose for a calibrated camera: homography on undistorted
// normalised coordinates, Zhang's eq. (14) with K = I, then refinement.
Result<geometry::RigidTransform> estimate_board_pose(const geometry::PinholeCamera& camera, const BoardCorners& corners,
                                                     BoardSize size, double square);

// Per-view fits (residuals, RMS) of known cameras and poses.
ViewFit fit_view(const geometry::PinholeCamera& camera, const geometry::RigidTransform& board_to_camera,
                 const BoardCorners& corners, BoardSize size, double square);

}  // namespace fabmark::calibration
