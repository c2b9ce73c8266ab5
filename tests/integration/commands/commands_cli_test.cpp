// SPDX-License-Identifier: MIT
// fabmark's commands end to end: what a user sees (exit code, message, JSON).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

using testing::run_fabmark;
using testing::ScratchDir;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

TEST(CommandsCli, RunOnTheVirtualRigWritesItsReport) {
  ScratchDir tmp("fabmark_run_cli_");
  // 1.5 s at 20 Hz: the virtual rig renders an IR pair in about 40 ms on one core,
  // so 20 Hz keeps every pair while the test stays short.
  const auto r = run_fabmark("run --seconds 1.5 --rate 20 --json --out " + tmp.path("report"), false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"pairs_per_s\"")) << r.out;
  // The cone stays in view along the whole trajectory: most pairs are tracked,
  // each within a millimetre (the tracker's eval gives 0.06 mm on this rig).
  EXPECT_GT(json_number(r.out, "tracked_fraction"), 0.5) << r.out;
  const auto at = r.out.find("\"pose_error_mm\": {\"mean\":");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double err = std::strtod(r.out.c_str() + at + 26, nullptr);
  EXPECT_GE(err, 0) << r.out;
  EXPECT_LT(err, 1.0) << r.out;
  // Misregistration on the object: at the exposure it is the calibration's (calibrate
  // rig's target, 1 mm); when shown it adds the motion over the latency, which the
  // prediction is there to take back (it was projected: "prediction": true).
  const auto mis = r.out.find("\"misregistration_mm\": {\"exposure\": ");
  ASSERT_NE(mis, std::string::npos) << r.out;
  EXPECT_LT(std::strtod(r.out.c_str() + mis + 35, nullptr), 1.0) << r.out;
  EXPECT_TRUE(has(r.out, "\"photon\": ")) << r.out;
  EXPECT_TRUE(has(r.out, "\"photon_predicted\": ")) << r.out;
  EXPECT_TRUE(has(r.out, "\"prediction\": true")) << r.out;
  EXPECT_TRUE(has(r.out, "\"world\": {\"motion\": {\"peak_speed_mm_s\": ")) << r.out;
  // The moving cone blurs in the IR pair; the cross-hair run has no RGB camera.
  EXPECT_TRUE(has(r.out, "\"ir_motion_blur\": {\"on\": true, \"exposure_ms\": 2.00}")) << r.out;
  EXPECT_TRUE(has(r.out, "\"rgb_motion_blur\": {\"on\": false, \"exposure_ms\": 0.00}")) << r.out;
  for (const char* f :
       {"ir_left.png", "ir_right.png", "projector.png", "pose_error.png", "summary.txt", "summary.json"})
    EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path("report") + "/" + f)) << f;
}

// A second printed object beside the cone (a bunny with its own spread layout):
// both tracked in the same loop, the second reported on its own; and with the
// compensation, both compensated in the same frames.
TEST(CommandsCli, RunTracksAFurtherObjectBesideTheFirst) {
  ScratchDir tmp("fabmark_run_objects_cli_");
  const std::string layout = tmp.path("bunny.yaml");
  ASSERT_EQ(run_fabmark("layout spread --object bunny --markers 22 --seed 3 -o " + layout).status, 0);
  const auto r = run_fabmark(
      "run --seconds 2 --rate 20 --json --further-objects " + layout + " --out " + tmp.path("report"), false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto at = r.out.find("\"further_objects\": [{\"object\": ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string further = r.out.substr(at);
  EXPECT_TRUE(has(further, "(bunny)")) << r.out;
  // Both stay in view beside each other: most pairs tracked, no wrong pose, each
  // within a millimetre as the first alone (RunOnTheVirtualRigWritesItsReport).
  EXPECT_GT(json_number(r.out, "tracked_fraction"), 0.5) << r.out;
  EXPECT_GT(json_number(further, "tracked_fraction"), 0.5) << r.out;
  EXPECT_EQ(json_number(further, "wrong_poses"), 0) << r.out;
  const auto err = further.find("\"pose_error_mm\": {\"mean\": ");
  ASSERT_NE(err, std::string::npos) << r.out;
  EXPECT_LT(std::strtod(further.c_str() + err + 26, nullptr), 1.0) << r.out;
  // Compensating both: the last frame's error against the texture projected as it
  // is (the markers of both objects show there) is lower (measured 18.8 against 60.0).
  const auto c = run_fabmark("run --compensation --seconds 3 --rate 20 --json --further-objects " + layout + " --out " +
                                 tmp.path("compensated"),
                             false);
  ASSERT_EQ(c.status, 0) << c.out;
  const auto ba = c.out.find("\"before_after\": {\"uncompensated\": ");
  ASSERT_NE(ba, std::string::npos) << c.out;
  const double before = std::strtod(c.out.c_str() + ba + 34, nullptr);
  const double after = json_number(c.out.substr(ba), "compensated");
  EXPECT_LT(after, before) << c.out;
  EXPECT_GT(json_number(c.out.substr(c.out.find("\"further_objects\"")), "tracked_fraction"), 0.5) << c.out;
}

TEST(CommandsCli, RunRefusesBadArguments) {
  ScratchDir tmp("fabmark_run_bad_");
  auto r = run_fabmark("run --rate -5");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "--rate")) << r.out;
  r = run_fabmark("run --hand -3");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "--hand")) << r.out;
  r = run_fabmark("run --rig " + tmp.path("no_such_rig.yaml"));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, "no_such_rig.yaml")) << r.out;
  r = run_fabmark("run --colour red");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "colour")) << r.out;
  // A picture that is not there, a material without a map, a viewer of two numbers.
  r = run_fabmark("run --texture " + tmp.path("no_such_picture.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "no_such_picture.png")) << r.out;
  {
    std::ofstream f(tmp.path("plain.mtl"));
    f << "newmtl plain\nKd 1 1 1\n";
  }
  r = run_fabmark("run --texture " + tmp.path("plain.mtl"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "plain.mtl: no material has a diffuse map (map_Kd)")) << r.out;
  r = run_fabmark("run --viewer 1,2");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "viewer '1,2'")) << r.out;
}

TEST(CommandsCli, RunOnAHardwareRigWhoseDevicesAreAbsentSaysWhichDevice) {
  ScratchDir tmp("fabmark_run_hw_");
  // A calibrated rig (the built-in one, written out) with a devices section whose
  // camera does not exist on this machine.
  auto sim = run_fabmark("sim render --frames 1 --out " + tmp.path("sim"));
  ASSERT_EQ(sim.status, 0) << sim.out;
  const std::string rig = tmp.path("rig.yaml");
  {
    std::ofstream f(rig);
    f << "fabmark_rig_version: 2\n"
         "ir_left: { image_size: [1280, 960], camera_matrix: [1800, 0, 639.5, 0, 1800, 479.5, 0, 0, 1],\n"
         "  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [0, 0, 0] }\n"
         "ir_right: { image_size: [1280, 960], camera_matrix: [1800, 0, 639.5, 0, 1800, 479.5, 0, 0, 1],\n"
         "  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [-200, 0, 0],\n"
         "  pose_calibrated: 1 }\n"
         "projector: { model: pinhole, image_size: [1280, 800], camera_matrix: [3200, 0, 639.5, 0, 3200, 399.5, 0, 0, "
         "1],\n  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [0, -100, 0] }\n"
         "devices:\n"
         "  ir_left: { path: /dev/v4l/by-id/fabmark-test-absent-camera, format: GREY, width: 1280, height: 960 }\n"
         "  ir_right: { path: /dev/v4l/by-id/fabmark-test-absent-camera-2, format: GREY, width: 1280, height: 960 }\n"
         "  strobe: { chip: gpiochip0, line: IR }\n"
         "  projector: { card: /dev/dri/card0 }\n";
  }
  const auto r = run_fabmark("run --seconds 1 --rig " + rig + " --layout " + tmp.path("sim/layout.yaml") + " --out " +
                             tmp.path("report"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "devices/ir_left")) << r.out;
  EXPECT_TRUE(has(r.out, "fabmark-test-absent-camera")) << r.out;
  EXPECT_TRUE(has(r.out, "plugged in")) << r.out;
  // Without a layout the message says what to give.
  const auto nolayout = run_fabmark("run --seconds 1 --rig " + rig + " --out " + tmp.path("report"));
  EXPECT_EQ(nolayout.status, 1);
  EXPECT_TRUE(has(nolayout.out, "--layout")) << nolayout.out;
}

TEST(CommandsCli, SimRenderThenPoseFindsTheRenderedPose) {
  ScratchDir tmp("fabmark_pose_cli_");
  const auto sim = run_fabmark("sim render --frames 1 --out " + tmp.path("sim"));
  ASSERT_EQ(sim.status, 0) << sim.out;
  for (const char* f :
       {"0000_ir_left.png", "0000_ir_right.png", "0000_depth_left.png", "0000_truth.yaml", "layout.yaml"})
    ASSERT_TRUE(std::filesystem::is_regular_file(tmp.path("sim") + "/" + f)) << f;
  const std::string d = tmp.path("sim") + "/";
  const auto r = run_fabmark(
      "pose --layout " + d + "layout.yaml --left " + d + "0000_ir_left.png --right " + d + "0000_ir_right.png --json",
      false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"status\": \"ok\"")) << r.out;
  cv::FileStorage truth(d + "0000_truth.yaml", cv::FileStorage::READ);
  cv::Mat t;
  truth["pose"]["t"] >> t;
  ASSERT_EQ(t.total(), 3u);
  const auto at = r.out.find("\"t\": [");
  ASSERT_NE(at, std::string::npos);
  double est[3];
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, "\"t\": [%lf, %lf, %lf]", &est[0], &est[1], &est[2]), 3);
  // The tracker's error on this rig is well below a millimetre (eval pose: 0.06 mm
  // mean over markers); the model origin sits inside the object, so 1 mm holds.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(est[i], t.at<double>(i), 1.0) << i;
  // Exit codes: a missing image is 1 with its name; missing flags are usage (2).
  const auto missing =
      run_fabmark("pose --layout " + d + "layout.yaml --left " + d + "nope.png --right " + d + "0000_ir_right.png");
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(has(missing.out, "nope.png")) << missing.out;
  EXPECT_EQ(run_fabmark("pose --left x.png").status, 2);
}

// The detection sweep on the virtual rig: a marker facing the camera is found on
// every surface at every size (8 mm at 500 mm is 22 px across, over twice the
// detector's 9 px minimum), and nothing else in these scenes is marker-like, so a
// false detection is a defect.
TEST(CommandsCli, EvalDetectionFindsAFacingMarkerAlwaysAndNothingElse) {
  ScratchDir tmp("fabmark_eval_detection_");
  const auto r = run_fabmark("eval detection --quick --json --plot " + tmp.path("d.png"), false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path("d.png")));
  int facing = 0;
  for (std::size_t at = 0; (at = r.out.find("\"tilt_deg\": 0, \"trials\": 4, \"found\": 4,", at)) != std::string::npos;
       ++at)
    ++facing;
  EXPECT_EQ(facing, 6) << r.out;  // 3 surfaces x 2 sizes (--quick), each 4 of 4
  EXPECT_EQ(json_number(r.out, "false_detections"), 0) << r.out;
  EXPECT_EQ(json_number(r.out, "images"), 3 * 2 * 9 * 4) << r.out;  // surfaces x sizes x tilts x axes
  EXPECT_EQ(run_fabmark("eval detection --appearance shiny").status, 2);
}

// Random scenes: every scene is counted once by its facing markers, and the
// tracker never gives a wrong pose (it says ambiguous, uncertain or not found).
TEST(CommandsCli, EvalScenesCountsEverySceneAndGivesNoWrongPose) {
  const auto r = run_fabmark("eval scenes --scenes 12 --seed 5 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(json_number(r.out, "scenes"), 12) << r.out;
  EXPECT_EQ(json_number(r.out, "wrong"), 0) << r.out;
  int counted = 0;
  for (std::size_t at = 0; (at = r.out.find("\"scenes\": ", at)) != std::string::npos; ++at)
    counted += std::atoi(r.out.c_str() + at + 10);
  EXPECT_EQ(counted, 12 + 12) << r.out;  // the total, then the buckets
  EXPECT_EQ(run_fabmark("eval scenes --scenes 0").status, 2);
}

// A hand swept across the cone: every frame lands in one occluded-fraction
// bucket, and in the quick set no pose is wrong (the tracker says it lost the
// object instead; the full run's one "wrong" frame is in app/registration/README.md).
TEST(CommandsCli, EvalOcclusionCountsEveryFrameAndGivesNoWrongPose) {
  const auto r = run_fabmark("eval occlusion --quick --compensation-seconds 0 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const int frames = static_cast<int>(json_number(r.out, "frames"));
  EXPECT_EQ(frames, 4 * 9) << r.out;  // --quick: 4 poses x 9 positions
  EXPECT_EQ(json_number(r.out, "acquired"), 4) << r.out;
  EXPECT_EQ(json_number(r.out, "tracked_wrong"), 0) << r.out;
  EXPECT_EQ(json_number(r.out, "scratch_wrong"), 0) << r.out;
  int counted = 0;
  for (std::size_t at = r.out.find("\"by_occluded_percent\"");
       (at = r.out.find("\"frames\": ", at)) != std::string::npos; ++at)
    counted += std::atoi(r.out.c_str() + at + 10);
  EXPECT_EQ(counted, frames) << r.out;
  // The sweep starts and ends beside the object, where no facing marker is hidden.
  const std::string clear_row = "{\"occluded\": \"0\", \"frames\": ";
  const auto clear = r.out.find(clear_row);
  ASSERT_NE(clear, std::string::npos) << r.out;
  EXPECT_GT(std::atoi(r.out.c_str() + clear + clear_row.size()), 0) << r.out;
  EXPECT_EQ(run_fabmark("eval occlusion --radius-mm 0").status, 2);
}

// Two objects moving side by side for half a second: every object-frame is
// counted, no pose is wrong and no ring is given to the wrong object (the eval's
// targets); a count beyond the objects there are is refused.
TEST(CommandsCli, EvalObjectsGivesNoRingToTheWrongObject) {
  const auto r = run_fabmark("eval objects --counts 2 --seconds 0.5 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(json_number(r.out, "object_frames"), 2 * 15) << r.out;  // 0.5 s at 30 Hz, two objects
  EXPECT_EQ(json_number(r.out, "wrong_poses"), 0) << r.out;
  EXPECT_EQ(json_number(r.out, "wrong_assignments"), 0) << r.out;
  EXPECT_GT(json_number(r.out, "pose_rate_pct"), 0) << r.out;
  const auto bad = run_fabmark("eval objects --counts 5");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("each count is 1 to 4"), std::string::npos) << bad.out;
}

TEST(CommandsCli, LayoutSpreadAndInfo) {
  ScratchDir tmp("fabmark_layout_cli_");
  const auto r = run_fabmark("layout spread --object cone --markers 12 --size 10 -o " + tmp.path("l.yaml"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "12 markers")) << r.out;
  const auto info = run_fabmark("layout info " + tmp.path("l.yaml"));
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_TRUE(has(info.out, "12 markers")) << info.out;
  EXPECT_NE(run_fabmark("layout info " + tmp.path("missing.yaml")).status, 0);
  EXPECT_EQ(run_fabmark("layout spread --object teapot -o " + tmp.path("t.yaml")).status, 1);
}

TEST(CommandsCli, MeshInfoAndConvert) {
  ScratchDir tmp("fabmark_mesh_cli_");
  const auto info = run_fabmark("mesh info cone");
  ASSERT_EQ(info.status, 0) << info.out;
  const auto conv = run_fabmark("mesh convert cone " + tmp.path("cone.obj"));
  ASSERT_EQ(conv.status, 0) << conv.out;
  const auto back = run_fabmark("mesh info " + tmp.path("cone.obj"));
  ASSERT_EQ(back.status, 0) << back.out;
  // The same triangle count both ways: the first number after "triangles".
  const auto tri = [](const std::string& s) {
    const auto at = s.find("triangles");
    return at == std::string::npos ? std::string() : s.substr(at, 20);
  };
  EXPECT_FALSE(tri(info.out).empty()) << info.out;
  EXPECT_EQ(tri(info.out), tri(back.out));
  EXPECT_NE(run_fabmark("mesh info " + tmp.path("none.ply")).status, 0);
}

// Real Gray-code captures of a real projector on a chessboard (shared/data, five
// poses): the camera and the projector calibrate.
TEST(CommandsCli, CalibrateProjectorFromRealCaptures) {
  ScratchDir tmp("fabmark_procam_");
  const std::string d = std::string(FABMARK_SHARED_DATA) + "/procam_graycode/capture_";
  const std::string dirs = d + "0 " + d + "1 " + d + "2 " + d + "3 " + d + "4";
  const auto r = run_fabmark(
      "calibrate projector --board 9x7 --projector 1024x768 --json --report " + tmp.path("report") + " " + dirs, false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto value = [&](const std::string& block, const std::string& key) {
    const auto at = r.out.find("\"" + block + "\": {");
    const auto k = r.out.find("\"" + key + "\": ", at);
    return at == std::string::npos || k == std::string::npos ? std::nan("")
                                                             : std::strtod(r.out.c_str() + k + key.size() + 4, nullptr);
  };
  // Corner localisation on a real, slightly defocused board is good to a few
  // tenths of a pixel (OpenCV's own stereo samples calibrate to 0.41-0.46 px).
  EXPECT_LT(value("camera", "rms_px"), 0.5) << r.out;
  // The target for projectors (issue 15): 0.6 px; Huang et al. report 0.64 px and
  // Moreno and Taubin 1.59 px on their data.
  EXPECT_LT(value("projector", "rms_px"), 0.6) << r.out;
  EXPECT_LT(value("stereo", "rms_px"), 0.6) << r.out;
  // The data's README: a lens of about 21 degrees across 1280 pixels, i.e.
  // fx = 640 / tan(10.5 deg) = 3453 px; "about" allows a few percent.
  const auto k = r.out.find("\"K\": [");
  ASSERT_NE(k, std::string::npos);
  EXPECT_NEAR(std::strtod(r.out.c_str() + k + 6, nullptr), 3453, 0.05 * 3453) << r.out;
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(
        std::filesystem::is_regular_file(tmp.path("report") + "/capture_" + std::to_string(i) + "_decoded.png"));
    EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path("report") + "/capture_" + std::to_string(i) + "_camera.png"));
  }
  // Refusals: a folder without the sequence, -o without --rig, too few poses.
  auto bad = run_fabmark("calibrate projector --board 9x7 --projector 1024x768 " + tmp.path("report") + " " + dirs);
  EXPECT_EQ(bad.status, 1);
  EXPECT_TRUE(has(bad.out, "graycode_00.png")) << bad.out;
  bad = run_fabmark("calibrate projector --board 9x7 --projector 1024x768 -o " + tmp.path("o.yaml") + " " + dirs);
  EXPECT_EQ(bad.status, 2);
  EXPECT_TRUE(has(bad.out, "-o needs --rig")) << bad.out;
  bad = run_fabmark("calibrate projector --board 9x7 --projector 1024x768 " + d + "0 " + d + "1");
  EXPECT_EQ(bad.status, 1);
  EXPECT_TRUE(has(bad.out, "at least 3")) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(tmp.path("o.yaml")));
  // Into a rig file: the capturing camera is the rig's rgb, posed 100 mm right of
  // IR-left; the projector lands in the file as a pinhole posed from IR-left.
  {
    std::ofstream f(tmp.path("in.yaml"));
    f << "fabmark_rig_version: 2\n"
         "rgb: { image_size: [1280, 1024], camera_matrix: [3440, 0, 590, 0, 3440, 530, 0, 0, 1],\n"
         "  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [-100, 0, 0],\n"
         "  pose_calibrated: 1 }\n";
  }
  const auto w = run_fabmark("calibrate projector --board 9x7 --projector 1024x768 --rig " + tmp.path("in.yaml") +
                             " -o " + tmp.path("out.yaml") + " " + dirs);
  ASSERT_EQ(w.status, 0) << w.out;
  cv::FileStorage out(tmp.path("out.yaml"), cv::FileStorage::READ);
  ASSERT_TRUE(out.isOpened());
  EXPECT_EQ(static_cast<std::string>(out["projector"]["model"]), "pinhole");
  cv::Mat t_proj;
  const cv::FileNode size = out["projector"]["image_size"];
  out["projector"]["T"] >> t_proj;
  ASSERT_TRUE(size.isSeq());
  EXPECT_EQ(static_cast<int>(size[0]), 1024);
  EXPECT_EQ(static_cast<int>(size[1]), 768);
  EXPECT_LT(static_cast<double>(out["projector"]["reprojection_error"]), 0.6);
  // T composed through the rgb pose: X_p = R_pc (X_left + (-100, 0, 0)) + t_pc.
  ASSERT_EQ(t_proj.total(), 3u);
  EXPECT_TRUE(std::isfinite(t_proj.at<double>(0)));
}

// The appliance's loop (compensation on the calibrated virtual rig) reports each
// stage's time; the stages are parts of one frame's work, so none of their medians
// can exceed the whole frame's. The tracking-only loop has nothing to compensate.
TEST(CommandsCli, BenchLoopReportsItsTimes) {
  const auto r = run_fabmark("bench loop --seconds 1 --frames-rendered 4 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"stage\": \"compensation\"")) << r.out;
  const auto p50 = [&](const std::string& key) {
    const auto at = r.out.find("\"" + key + "\": {\"p50\": ");
    return at == std::string::npos ? -1.0 : std::strtod(r.out.c_str() + at + key.size() + 12, nullptr);
  };
  const double whole = p50("cycle_ms");
  ASSERT_GT(whole, 0) << r.out;
  for (const char* stage : {"track", "render", "compensate", "present"}) {
    EXPECT_GE(p50(stage), 0) << stage << ": " << r.out;
    EXPECT_LE(p50(stage), whole) << stage << ": " << r.out;
  }
  EXPECT_GT(p50("render"), 0) << r.out;  // the model is rendered on every frame with a pose
  const auto crosshair = run_fabmark("bench loop --crosshair --seconds 1 --frames-rendered 4 --json", false);
  ASSERT_EQ(crosshair.status, 0) << crosshair.out;
  EXPECT_TRUE(has(crosshair.out, "\"compensate\": null")) << crosshair.out;
  EXPECT_EQ(run_fabmark("bench loop --rate 0").status, 2);
}

// Registration to photon at 0.25 m/s (issue #16's target speed), the loop at 60 Hz
// on replayed IR pairs. Shown without prediction, a frame is where the cone was
// about two periods (33 ms) earlier: 250 mm/s x 33 ms = 8.3 mm at the swing's
// fastest, a mean of several millimetres over it. Predicted to its vblank, the
// target is 1 mm; at its exposure the tracker on this (perfectly calibrated) rig
// is within 0.1 mm (eval pose: 0.06 mm mean marker error).
TEST(CommandsCli, BenchLoopPredictsThePoseToThePhoton) {
  const auto r = run_fabmark("bench loop --crosshair --rate 60 --seconds 3 --speed 250 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto value = [&](const std::string& key) {
    const auto at = r.out.find("\"" + key + "\": ");
    return at == std::string::npos ? -1.0 : std::strtod(r.out.c_str() + at + key.size() + 4, nullptr);
  };
  EXPECT_LT(value("exposure"), 0.1) << r.out;
  EXPECT_GT(value("photon"), 3.0) << r.out;
  EXPECT_LT(value("photon_predicted"), 1.0) << r.out;
  EXPECT_TRUE(has(r.out, "\"prediction\": true")) << r.out;
}

// A short soak (about 15 s, the CI's share): the tracking loop at 120 Hz reports
// each interval; after warm-up its threads allocate nothing and the resident
// memory does not grow (a leak of a frame's worth would show within seconds).
TEST(CommandsCli, BenchSoakReportsMemoryAllocationsAndMissesPerInterval) {
  const auto r = run_fabmark("bench soak --minutes 0.2 --interval-s 4 --frames-rendered 8 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto value = [&](const std::string& key) {
    const auto at = r.out.rfind("\"" + key + "\": ");
    return at == std::string::npos ? -1.0 : std::strtod(r.out.c_str() + at + key.size() + 4, nullptr);
  };
  EXPECT_TRUE(has(r.out, "{\"interval\": 2, \"resident_mib\": ")) << r.out;
  EXPECT_EQ(value("allocations"), 0) << r.out;
  EXPECT_GE(value("resident_change_max_mib"), 0) << r.out;
  EXPECT_LT(value("resident_change_max_mib"), 1.0) << r.out;
  EXPECT_GE(value("deadline_misses"), 0) << r.out;
  EXPECT_GT(value("frames"), 0.2 * 60 * 120 * 0.8) << r.out;  // the loop kept (most of) its rate
  EXPECT_EQ(run_fabmark("bench soak --minutes 0").status, 2);
}

}  // namespace
}  // namespace fabmark
