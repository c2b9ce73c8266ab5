// SPDX-License-Identifier: MIT
// A calibrated stereo pair and triangulation from pixel coordinates: linear (DLT
// on undistorted normalised coordinates), then Gauss-Newton on the 3-D point to
// minimise the pixel reprojection error in both images, distortion included.
#pragma once

#include <Eigen/Core>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "platform/status.hpp"

namespace fabmark::geometry {

struct StereoPair {
  PinholeCamera left;
  PinholeCamera right;
  RigidTransform right_from_left;  // X_right = R X_left + t (OpenCV stereoCalibrate's R, T)
};

struct Triangulation {
  Eigen::Vector3d point_left = Eigen::Vector3d::Zero();  // in the left camera frame, mm
  double reprojection_px = 0;                            // RMS over both images of the refined point
  double left_error_px = 0;
  double right_error_px = 0;
};

Result<Triangulation> triangulate(const StereoPair& pair, const Eigen::Vector2d& px_left,
                                  const Eigen::Vector2d& px_right, int refine_iterations = 5);

// Distance of the right pixel from the epipolar line of the left pixel, in right
// image pixels (lines in undistorted coordinates, scaled by the right focal length).
double epipolar_distance_px(const StereoPair& pair, const Eigen::Vector2d& left_normalized,
                            const Eigen::Vector2d& right_normalized) noexcept;

}  // namespace fabmark::geometry
