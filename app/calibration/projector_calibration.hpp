// SPDX-License-Identifier: MIT
// Projector calibration from Gray code projected onto a chessboard (Moreno and
// Taubin, "Simple, Accurate, and Robust Projector-Camera Calibration", 3DIMPVT
// 2012): at each pose the camera sees the board under white light (corners) and
// under the Gray-code sequence (a projector pixel for every decoded camera
// pixel). Each corner is carried into the projector through a homography fitted
// to the decoded pixels around it (local: the board is planar there and the
// lens distortion of both devices is nearly affine over a small window), so the
// projector becomes a second camera that "saw" the board's corners. Zhang's method
// then calibrates it, and the camera-projector pair is calibrated as a stereo pair.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/calibration/board.hpp"
#include "app/calibration/camera_calibration.hpp"
#include "app/calibration/stereo_calibration.hpp"
#include "app/compensation/pixel_map.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

struct LocalHomographyOptions {
  // Half size of the camera window around each corner: 23 gives Moreno and
  // Taubin's 47 x 47 pixels.
  int half_window = 23;
  // Fewer decoded pixels than this in the window: the corner is not carried over.
  int min_points = 60;
  // Decoded pixels farther than this from the first fit (projector px) are
  // refused and the homography refitted: stripe edges and inter-reflections
  // decode to wrong codes; a correct one lies within a pixel of the fit.
  double outlier_px = 2.0;
};

struct ProjectorCorners {
  BoardCorners projector;  // in projector pixels, detector order; empty when a corner failed
  int failed_corner = -1;  // the first corner that could not be carried over
  double fit_rms_px = 0;   // RMS of the local fits' inliers, projector px
};

// Carries the camera's board corners into the projector through `map`.
Result<ProjectorCorners> corners_in_projector(const BoardCorners& camera_corners, const compensation::PixelMap& map,
                                              const LocalHomographyOptions& options, const std::string& name);

struct ProjectorView {
  BoardCorners camera;     // corners in the camera image (white light)
  BoardCorners projector;  // the same corners in projector pixels
};

struct ProjectorCalibration {
  CameraCalibration camera;
  CameraCalibration projector;
  StereoCalibration stereo;  // first = camera, second = projector: X_projector = R X_camera + t
};

// At least three views. Intrinsics of both from their own Zhang fits, then the
// pair refined jointly (intrinsics and relative pose).
Result<ProjectorCalibration> calibrate_projector(const std::vector<ProjectorView>& views, BoardSize size, double square,
                                                 int camera_width, int camera_height, int projector_width,
                                                 int projector_height);

// The share of camera pixels inside the board's outer corners that decoded.
double decoded_fraction_in_board(const BoardCorners& corners, BoardSize size, const compensation::PixelMap& map);
// The decoded map as a picture: projector column in red, row in green, black where
// nothing decoded; the board's corners (if any) as white dots. BGR.
cv::Mat decoded_map_picture(const compensation::PixelMap& map, const BoardCorners& corners);

}  // namespace fabmark::calibration

namespace fabmark::calibration {

// A projector coaxial with the camera (the paper's beam splitter) is a camera at
// the same centre: it sends the camera ray r to the pixel K_p R r. The dense Gray-
// code map on any surface gives that homography from the camera's undistorted
// rays (its calibrated lens) to projector pixels; an RQ split gives the
// projector's intrinsics and its rotation relative to the camera, far better
// conditioned than Zhang's fit on a few board poses at a narrow field of view.
struct CoaxialProjector {
  geometry::PinholeCamera projector;                            // no distortion of its own is modelled
  Eigen::Matrix3d R_from_camera = Eigen::Matrix3d::Identity();  // X_projector = R X_camera
  double rms_px = 0;                                            // of the map against the model
  std::size_t points = 0;
};
Result<CoaxialProjector> coaxial_projector(const compensation::PixelMap& map, const geometry::PinholeCamera& camera,
                                           int stride = 4);

}  // namespace fabmark::calibration
