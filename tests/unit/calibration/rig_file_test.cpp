// SPDX-License-Identifier: MIT
// Rig files: round trip, and a message naming the key for each kind of damage.
#include "app/calibration/rig_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace fabmark::calibration {
namespace {

Rig sample_rig() {
  Rig rig;
  rig.square_size = 25;
  rig.stereo_rms = 0.42;
  RigCamera left;
  left.camera.fx = 536.1;
  left.camera.fy = 536.0;
  left.camera.cx = 342.3;
  left.camera.cy = 235.5;
  left.camera.width = 640;
  left.camera.height = 480;
  left.camera.distortion = {-0.26, -0.05, 0.0018, -0.0003, 0.25};
  left.rms = 0.41;
  left.views = 13;
  left.pose_calibrated = true;
  rig.ir_left = left;
  RigCamera right = left;
  right.camera.fx = 542.3;
  right.from_ir_left.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.0003, 0.0035, -0.0041));
  right.from_ir_left.t = Eigen::Vector3d(-83.6, 1.04, 1.3);
  rig.ir_right = right;
  return rig;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RigFile, RoundTripKeepsEveryValue) {
  const std::string path = ::testing::TempDir() + "/rig_round_trip.yaml";
  const Rig rig = sample_rig();
  ASSERT_TRUE(write_rig(path, rig).is_ok());
  const auto back = read_rig(path);
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  ASSERT_TRUE(back->ir_left && back->ir_right);
  EXPECT_FALSE(back->rgb);
  EXPECT_EQ(back->square_size, 25);
  EXPECT_EQ(back->stereo_rms, 0.42);
  const auto& a = rig.ir_right->camera;
  const auto& b = back->ir_right->camera;
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.distortion.k3, b.distortion.k3);
  EXPECT_EQ(a.width, b.width);
  EXPECT_LT((rig.ir_right->from_ir_left.R - back->ir_right->from_ir_left.R).norm(), 1e-15);
  EXPECT_EQ(rig.ir_right->from_ir_left.t, back->ir_right->from_ir_left.t);
  EXPECT_EQ(back->ir_left->views, 13);
  EXPECT_TRUE(back->ir_left->pose_calibrated);
}

TEST(RigFile, ErrorsNameTheFileAndTheKey) {
  const auto text = format_rig(sample_rig());
  ASSERT_TRUE(text.is_ok());
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::string k = "   camera_matrix: !!opencv-matrix\n      rows: 3";
  const Case cases[] = {
      {replace(*text, "fabmark_rig_version: 1", "fabmark_rig_version: 7"), "rig.yaml: fabmark_rig_version"},
      {replace(*text, k, "   camera_matrix_typo: !!opencv-matrix\n      rows: 3"), "ir_left/camera_matrix: missing"},
      {replace(*text, "image_size: [ 640, 480 ]", "image_size: [ 640 ]"), "ir_left/image_size"},
      {replace(*text, "dt: d\n      data: [ 5.361", "dt: d\n      data: [ -5.361"), "ir_left/camera_matrix"},
      {replace(*text, "data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]", "data: [ 2., 0., 0., 0., 1., 0., 0., 0., 1. ]"),
       "ir_left/R: expected a 3x3 rotation"},
      {replace(*text, "      rows: 5\n      cols: 1", "      rows: 4\n      cols: 1"),
       "ir_left/distortion_coefficients"},
      {"%YAML:1.0\n---\nfabmark_rig_version: 1\n", "no camera block"},
      {"this: [is: not, yaml", "rig.yaml"},
  };
  for (const auto& c : cases) {
    const auto r = parse_rig(c.text, "rig.yaml");
    ASSERT_FALSE(r.is_ok()) << c.expect;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << r.status().message();
  }
}

TEST(RigFile, MissingFileAndEmptyRigAreErrors) {
  EXPECT_FALSE(read_rig(::testing::TempDir() + "/no_such_rig.yaml").is_ok());
  const std::string path = ::testing::TempDir() + "/empty_rig.yaml";
  EXPECT_FALSE(write_rig(path, Rig{}).is_ok());
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace fabmark::calibration
