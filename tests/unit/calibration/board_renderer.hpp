// SPDX-License-Identifier: MIT
// Test images with a known truth: a chessboard rendered through a PinholeCamera
// (distortion included) at a given pose. Each pixel averages a grid of sub-pixel
// rays, so edges are anti-aliased as a real sensor integrates them.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "app/calibration/board.hpp"
#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"

namespace fabmark::calibration::testing {

struct RenderSettings {
  int supersampling = 4;   // rays per pixel side
  double margin = 0.7;     // white border around the squares, in squares
  double noise_sigma = 0;  // Gaussian pixel noise, grey levels (fixed seed)
  unsigned seed = 1;
};

// Renders views of one camera; the undistorted ray of every sub-pixel is
// computed once and shared by all poses.
class BoardRenderer {
 public:
  BoardRenderer(const geometry::PinholeCamera& camera, BoardSize board, double square, const RenderSettings& settings);
  [[nodiscard]] cv::Mat render(const geometry::RigidTransform& board_to_camera) const;
  // The true pixel position of every inner corner, detector order.
  [[nodiscard]] std::vector<Eigen::Vector2d> corners(const geometry::RigidTransform& board_to_camera) const;

 private:
  geometry::PinholeCamera camera_;
  BoardSize board_;
  double square_;
  RenderSettings settings_;
  std::vector<Eigen::Vector2f> rays_;  // normalised (x, y), NaN where undistortion fails
};

// Board -> camera pose placing the board centre at `centre` (camera frame)
// after rotating it by `rx`, `ry`, `rz` radians about the camera's axes.
geometry::RigidTransform board_pose(BoardSize board, double square, const Eigen::Vector3d& centre, double rx, double ry,
                                    double rz);

}  // namespace fabmark::calibration::testing
