// SPDX-License-Identifier: MIT
#include "opencv_reference.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

namespace fabmark::calibration::testing {
namespace {

const std::string kDir = std::string(FABMARK_TEST_DATA) + "/stereo/";

cv::FileStorage open(const std::string& file) {
  cv::FileStorage fs(kDir + file, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  EXPECT_TRUE(fs.isOpened()) << kDir + file;
  return fs;
}

Eigen::Matrix3d matrix3(const cv::FileNode& n) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = static_cast<double>(n[r][c]);
  }
  return m;
}

}  // namespace

std::vector<std::string> stereo_ids() {
  return {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"};
}

std::string stereo_image(const std::string& side, const std::string& id) { return kDir + side + id + ".jpg"; }

std::map<std::string, std::vector<Eigen::Vector2d>> reference_corners(const std::string& side) {
  std::map<std::string, std::vector<Eigen::Vector2d>> out;
  const cv::FileStorage fs = open("corners_" + side + ".json");
  const cv::FileNode corners = fs["corners"];
  for (auto it = corners.begin(); it != corners.end(); ++it) {
    const cv::FileNode list = *it;
    std::vector<Eigen::Vector2d> pts;
    for (auto p = list.begin(); p != list.end(); ++p) {
      pts.emplace_back(static_cast<double>((*p)[0]), static_cast<double>((*p)[1]));
    }
    out[list.name()] = pts;
  }
  return out;
}

ReferenceCamera reference_camera(const std::string& side) {
  const cv::FileStorage fs = open("opencv_stereo_reference.json");
  const cv::FileNode c = fs[side]["calibrateCamera"];
  ReferenceCamera r;
  r.rms = static_cast<double>(c["rms"]);
  r.K = matrix3(c["K"]);
  for (int k = 0; k < 5; ++k) r.D(k) = static_cast<double>(c["dist_k1_k2_p1_p2_k3"][k]);
  return r;
}

ReferenceStereo reference_stereo() {
  const cv::FileStorage fs = open("opencv_stereo_reference.json");
  const cv::FileNode s = fs["stereo"]["stereoCalibrate"];
  ReferenceStereo r;
  r.rms = static_cast<double>(s["rms"]);
  r.R = matrix3(s["R"]);
  for (int k = 0; k < 3; ++k) r.T(k) = static_cast<double>(s["T"][k]);
  r.baseline = static_cast<double>(s["baseline"]);
  return r;
}

}  // namespace fabmark::calibration::testing
