// SPDX-License-Identifier: MIT
// Stereo measurement of marker centres (paper section 3.3): detections of the two
// IR cameras are paired along epipolar lines, triangulated, and pairs whose
// refined 3-D point does not reproject onto both detections are dropped.
//
// Pairing is a global greedy assignment over all candidate pairs within the
// epipolar tolerance, cheapest first (epipolar distance plus a penalty for
// unequal apparent ring sizes): a detection is used once, so two markers on one
// epipolar line cannot both claim the same partner. A wrong pairing that survives
// is a spurious 3-D point, which identification is built to ignore.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "app/geometry/stereo.hpp"
#include "app/markers/detector.hpp"

namespace fabmark::registration {

struct StereoConfig {
  // Distance from the epipolar line, right-image px. A calibration good to ~0.3 px
  // RMS with detections good to 0.1 px leaves pairs within 1 px; 2 px is margin.
  double epipolar_tolerance_px = 2.0;
  double max_reprojection_px = 1.0;  // RMS over both images of the refined point
  double min_depth_mm = 100;         // the working volume along the left camera's axis
  double max_depth_mm = 3000;
  double max_diameter_ratio = 1.8;  // ring diameters of a true pair are within this factor
  // The layout's marker sizes (0: unknown). A ring of size s imaged d px across
  // lies near z = f s / d; tilt shrinks d by sqrt(cos) of the tilt (so f s / d
  // overestimates z) and binarisation can grow the ring a little, so the true
  // depth is within [0.5, 1.3] of f s / d in each camera (0.5: tilts up to 75
  // degrees). A pair that triangulates elsewhere is two different markers on one
  // epipolar line.
  double marker_size_min_mm = 0, marker_size_max_mm = 0;
  int max_points = 64;
};

struct StereoMarker {
  Eigen::Vector3d point_left = Eigen::Vector3d::Zero();  // mm, IR-left camera frame
  Eigen::Vector2d px_left = Eigen::Vector2d::Zero();
  Eigen::Vector2d px_right = Eigen::Vector2d::Zero();
  double reprojection_px = 0;
  int left = -1, right = -1;  // indices into the detection lists
};

class StereoMatcher {
 public:
  StereoMatcher(const geometry::StereoPair& pair, const StereoConfig& config);

  // The span stays valid until the next call.
  std::span<const StereoMarker> match(std::span<const markers::MarkerDetection> left,
                                      std::span<const markers::MarkerDetection> right);

 private:
  struct Candidate {
    double cost;
    int left, right;
  };
  geometry::StereoPair pair_;
  StereoConfig config_;
  std::vector<Eigen::Vector2d> left_normalized_, right_normalized_;
  std::vector<char> left_ok_, right_ok_, left_used_, right_used_;
  std::vector<Candidate> candidates_;
  std::vector<StereoMarker> points_;
};

}  // namespace fabmark::registration
