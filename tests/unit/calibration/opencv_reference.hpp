// SPDX-License-Identifier: MIT
// OpenCV 4.6's results on OpenCV's sample stereo images (tests/data/stereo/,
// computed by shared/data/make_reference.py), read with cv::FileStorage (JSON).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace fabmark::calibration::testing {

// The 13 pair ids (OpenCV ships no pair 10).
std::vector<std::string> stereo_ids();
std::string stereo_image(const std::string& side, const std::string& id);

// corners_<side>.json: file name -> 54 corners in OpenCV's order.
std::map<std::string, std::vector<Eigen::Vector2d>> reference_corners(const std::string& side);

struct ReferenceCamera {
  double rms = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 5, 1> D = Eigen::Matrix<double, 5, 1>::Zero();
};
struct ReferenceStereo {
  double rms = 0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  double baseline = 0;
};
ReferenceCamera reference_camera(const std::string& side);
ReferenceStereo reference_stereo();

}  // namespace fabmark::calibration::testing
