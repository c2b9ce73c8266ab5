// SPDX-License-Identifier: MIT
// `fabmark calibrate` end to end: a rig file from OpenCV's sample pairs, and for
// each kind of bad input a clear message and no rig file.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "app/cli/commands.hpp"
#include "app/image/image_io.hpp"
#include "app/rig/rig_file.hpp"
#include "opencv_reference.hpp"
#include "synthetic_rig.hpp"

namespace fabmark::calibration {
namespace {

using testing::stereo_ids;
using testing::stereo_image;

struct CommandRun {
  int code = -1;
  std::string out, err;
};

CommandRun calibrate(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  CommandRun r;
  r.code = cli::cmd_calibrate(static_cast<int>(argv.size()), argv.data());
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/calibrate_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

TEST(CalibrateCommand, StereoPairsGiveARigFileJsonAndReport) {
  const std::string dir = fresh_dir("stereo");
  std::vector<std::string> args = {"--board", "9x6",      "--square",     "1", "-o", dir + "/rig.yaml",
                                   "--json",  "--report", dir + "/report"};
  for (const auto& id : stereo_ids()) {
    args.insert(args.end(), {"--left", stereo_image("left", id), "--right", stereo_image("right", id)});
  }
  const CommandRun r = calibrate(args);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* key : {"{\"cameras\": {\"ir_left\": {\"rms\": ", "\"K\": [", "\"D\": [", "\"views_used\": 13",
                          "\"ir_right\": {", "\"stereo\": {\"rms\": ", "\"R\": [", "\"T\": [-3.34"}) {
    EXPECT_TRUE(contains(r.out, key)) << key << " in " << r.out;
  }
  EXPECT_TRUE(contains(r.err, "[26/26]"));     // progress
  EXPECT_TRUE(contains(r.err, "left02.jpg"));  // the table
  const auto rig = rig::read_rig_file(dir + "/rig.yaml");
  ASSERT_TRUE(rig.is_ok()) << rig.status().message();
  ASSERT_TRUE(rig->ir_left && rig->ir_right);
  EXPECT_NEAR(rig->ir_right->from_ir_left.t.norm(), testing::reference_stereo().baseline, 0.02);
  EXPECT_TRUE(std::filesystem::exists(dir + "/report/ir_left_left01.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/report/ir_right_right14.png"));
}

TEST(CalibrateCommand, RgbPoseComesFromPairsWithIrLeft) {
  // OpenCV's right camera stands in for the RGB camera: its pose relative to
  // IR-left must come out as the stereo pose does.
  const std::string dir = fresh_dir("rgb");
  std::vector<std::string> args = {"--board", "9x6", "--square", "1", "-o", dir + "/rig.yaml", "--json"};
  for (const auto& id : stereo_ids()) {
    args.insert(args.end(), {"--images", stereo_image("left", id), "--rgb", stereo_image("right", id), "--rgb-ir-left",
                             stereo_image("left", id)});
  }
  const CommandRun r = calibrate(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "\"rgb\": {\"rms\": ")) << r.out;
  EXPECT_TRUE(contains(r.out, "\"rgb_from_ir_left\": {\"rms\": ")) << r.out;
  const auto rig = rig::read_rig_file(dir + "/rig.yaml");
  ASSERT_TRUE(rig.is_ok()) << rig.status().message();
  ASSERT_TRUE(rig->ir_left && rig->rgb);
  EXPECT_FALSE(rig->ir_right);
  EXPECT_TRUE(rig->rgb->pose_calibrated);
  const auto ref = testing::reference_stereo();
  EXPECT_NEAR(rig->rgb->from_ir_left.t.norm(), ref.baseline, 0.02);
  EXPECT_LT(rig->rgb->from_ir_left.rotation_angle_to({ref.R, ref.T}) * 180 / M_PI, 0.05);
  EXPECT_GT(rig->rgb_rms, 0);
}

TEST(CalibrateCommand, NoBoardInTheImagesMeansNoRigFile) {
  const std::string dir = fresh_dir("no_board");
  std::vector<std::string> args = {"--board", "9x6", "--square", "25", "-o", dir + "/rig.yaml"};
  for (int k = 0; k < 4; ++k) {
    cv::Mat blank(480, 640, CV_8U, cv::Scalar(100 + 20 * k));
    cv::circle(blank, {320, 240}, 50 + 20 * k, cv::Scalar(20), -1);
    const std::string path = dir + "/blank" + std::to_string(k) + ".png";
    ASSERT_TRUE(image::write_image(path, blank).is_ok());
    args.insert(args.end(), {"--images", path});
  }
  const CommandRun r = calibrate(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "blank0.png: no 9x6 chessboard found")) << r.err;
  EXPECT_TRUE(contains(r.err, "found in 0 of 4 images; need at least 3")) << r.err;
  EXPECT_TRUE(contains(r.err, "no rig file written"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/rig.yaml"));
}

TEST(CalibrateCommand, WrongBoardSizeMeansNoRigFile) {
  const std::string dir = fresh_dir("wrong_size");
  std::vector<std::string> args = {"--board", "8x6", "--square", "25", "-o", dir + "/rig.yaml"};
  for (const auto& id : {"01", "02", "03", "04"}) args.insert(args.end(), {"--images", stereo_image("left", id)});
  const CommandRun r = calibrate(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "left01.jpg: no 8x6 chessboard found")) << r.err;
  EXPECT_TRUE(contains(r.err, "found in 0 of 4 images")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/rig.yaml"));
}

TEST(CalibrateCommand, FewerThanThreeUsableViewsMeansNoRigFile) {
  const std::string dir = fresh_dir("two_views");
  cv::Mat blank(480, 640, CV_8U, cv::Scalar(128));
  ASSERT_TRUE(image::write_image(dir + "/blank.png", blank).is_ok());
  const CommandRun r =
      calibrate({"--board", "9x6", "--square", "25", "-o", dir + "/rig.yaml", "--images", stereo_image("left", "01"),
                 "--images", stereo_image("left", "03"), "--images", dir + "/blank.png"});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "ir_left: the board was found in 2 of 3 images; need at least 3 usable views")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/rig.yaml"));
}

TEST(CalibrateCommand, FrontoParallelViewsMeansNoRigFile) {
  const std::string dir = fresh_dir("fronto");
  std::vector<std::string> args = {"--board", "9x6", "--square", "25", "-o", dir + "/rig.yaml"};
  int k = 0;
  for (const auto& centre : {Eigen::Vector3d(0, 0, 450), Eigen::Vector3d(-40, 25, 420), Eigen::Vector3d(35, -30, 520),
                             Eigen::Vector3d(20, 30, 480)}) {
    const auto pose = testing::board_pose(testing::kSyntheticBoard, testing::kSyntheticSquare, centre, 0, 0, 0.3 * k);
    const std::string path = dir + "/fronto" + std::to_string(k++) + ".png";
    ASSERT_TRUE(image::write_image(path, testing::synthetic_renderer().render(pose)).is_ok());
    args.insert(args.end(), {"--images", path});
  }
  const CommandRun r = calibrate(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "[4/4]")) << r.err;
  EXPECT_TRUE(contains(r.err, "board planes are (nearly) parallel")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/rig.yaml"));
}

TEST(CalibrateCommand, BadArgumentsAreUsageErrors) {
  const std::string out = ::testing::TempDir() + "/calibrate_bad_args.yaml";
  EXPECT_EQ(calibrate({"--board", "9by6", "--square", "1", "-o", out, "--images", "x.png"}).code, 1);
  EXPECT_EQ(calibrate({"--board", "9x6", "--square", "1", "--images", "x.png"}).code, 2);           // no -o
  EXPECT_EQ(calibrate({"--board", "9x6", "--square", "1", "-o", out, "--left", "a.png"}).code, 1);  // unpaired
  EXPECT_EQ(calibrate({"--board", "9x6", "--square", "1", "-o", out, "--imagez", "a.png"}).code, 2);
  const CommandRun missing = calibrate({"--board", "9x6", "--square", "1", "-o", out, "--images", "/no/such.png"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_TRUE(contains(missing.err, "/no/such.png")) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace fabmark::calibration
