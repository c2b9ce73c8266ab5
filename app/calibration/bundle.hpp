// SPDX-License-Identifier: MIT
// Levenberg-Marquardt refinement of cameras and board poses by reprojection
// error, the one optimiser behind single-camera, stereo and RGB calibration.
//
// An observation is a board corner seen by a camera through a chain of poses:
//   Y = R_view X + t_view                 (board -> reference camera)
//   Z = R_rig Y + t_rig                   (reference -> this camera; optional)
//   pixel = PinholeCamera::project(Z)     (OpenCV's Brown-Conrady model)
// Parameters: per camera fx fy cx cy k1 k2 p1 p2 k3 (or fixed), per pose a
// rotation increment (R <- exp([w]x) R, so no singularity of Euler angles or of
// the rotation vector at pi) and a translation. Jacobians are analytic: the
// chain rule through d(pixel)/dZ = diag(fx, fy) D(x_n) [I/z, -x_n/z] with D the
// distortion Jacobian, dZ/dw = -[R Y]x. Damping is Marquardt's (lambda times
// diag(J^T J)), so pixels, focal lengths and radians need no manual scaling.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

struct BundleObservation {
  int camera = 0;
  int view_pose = 0;  // board -> reference camera
  int rig_pose = -1;  // reference -> observing camera; -1 when the camera is the reference
  Eigen::Vector3d board_point = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

struct BundleProblem {
  std::vector<geometry::PinholeCamera> cameras;
  std::vector<bool> camera_fixed;  // one per camera
  std::vector<geometry::RigidTransform> poses;
  std::vector<BundleObservation> observations;
};

struct BundleOptions {
  int max_iterations = 200;
  // Stop when an accepted step lowers the squared error by less than this
  // fraction (OpenCV's calibrateCamera stops at 30 iterations or DBL_EPSILON).
  double relative_tolerance = 1e-12;
};

struct BundleReport {
  int iterations = 0;
  double initial_rms = 0;  // sqrt(sum |e|^2 / observations), OpenCV's definition
  double final_rms = 0;
};

// Refines `problem` in place. Fails when a point falls behind its camera at the
// start, or the normal equations are singular (a parameter the data cannot fix).
Result<BundleReport> refine_bundle(BundleProblem& problem, const BundleOptions& options);

// Reprojection residual (projected - observed, pixels) of one observation; empty
// when the point is behind the camera.
std::optional<Eigen::Vector2d> reprojection_residual(const BundleProblem& problem, const BundleObservation& o);

}  // namespace fabmark::calibration
