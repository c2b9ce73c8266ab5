// SPDX-License-Identifier: MIT
// `fabmark calibrate rig` and `fabmark eval calibration` on the virtual rig, end
// to end, as a user runs them: the rig file written, read back and used by
// `fabmark run`; the refusals a user meets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/rig/rig_file.hpp"
#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

using testing::run_fabmark;
using testing::ScratchDir;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The number after "key": at or after `from` (the key's first occurrence there).
double json_number(const std::string& json, const std::string& key, std::size_t from = 0) {
  const auto at = json.find("\"" + key + "\":", from);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

TEST(CalibrateRigCli, CalibratesTheVirtualRigAndTheAppliancesRunsOnTheFile) {
  ScratchDir tmp("fabmark_calibrate_rig_");
  const std::string rig = tmp.path("rig.yaml");
  const auto r = run_fabmark(
      "calibrate rig -o " + rig + " --views 5 --projector-poses 3 --json --report " + tmp.path("report"), false);
  ASSERT_EQ(r.status, 0) << r.out;
  // The target for the cameras (0.3 px): the virtual sensor's noise puts
  // corners within ~0.05 px, so a wrong model or a board that moved between the
  // cameras' exposures shows far above it.
  for (const char* cam : {"ir_left", "ir_right", "rgb"}) {
    const double rms = json_number(r.out, "rms_px", r.out.find(std::string("\"") + cam + "\""));
    EXPECT_GT(rms, 0) << cam << r.out;
    EXPECT_LT(rms, 0.3) << cam << r.out;
  }
  // The built-in world's IR baseline is 200 mm (rig/virtual_world.cpp); the
  // issue's target is 0.2 %.
  EXPECT_NEAR(json_number(r.out, "baseline_mm"), 200.0, 0.4) << r.out;
  // The virtual projector shares the RGB camera's centre: the board poses place it
  // there within millimetres (written as coaxial, or as a pinhole turned about that
  // centre when the dense map shows a rotation).
  EXPECT_LT(json_number(r.out, "centre_offset_mm"), 5.0) << r.out;
  // The white surface stands at the world's reference distance, 1000 mm from the
  // RGB camera; IR stereo at 500 mm with a 200 mm baseline and 0.05 px corners
  // places it within a fraction of a millimetre; 3 mm allows the board's 1 mm
  // thickness and the pair's calibration error.
  EXPECT_NEAR(json_number(r.out, "distance_mm"), 1000.0, 3.0) << r.out;
  for (const char* f : {"rig.yaml", "rig.pixel_map.bin", "rig.colour_mixing.bin", "report/ir_left_coverage.png",
                        "report/rgb_residuals.png", "report/surface_decoded.png", "report/projector_pose1_decoded.png"})
    EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path(f))) << f;
  auto file = rig::read_rig_file(rig);
  ASSERT_TRUE(file) << file.status().c_str();
  ASSERT_TRUE(file->projector && file->radiometry);
  EXPECT_EQ(file->projector->pixel_map, "rig.pixel_map.bin");
  EXPECT_EQ(file->radiometry->colour_mixing, "rig.colour_mixing.bin");
  ASSERT_TRUE(file->virtual_world.has_value());
  // The appliance runs on the file: tracking and the closed loop with the measured
  // map and V, E.
  const auto run =
      run_fabmark("run --rig " + rig + " --compensation --seconds 3 --rate 20 --json --out " + tmp.path("run"), false);
  ASSERT_EQ(run.status, 0) << run.out;
  EXPECT_GT(json_number(run.out, "tracked_fraction"), 0.5) << run.out;
  EXPECT_FALSE(has(run.out, "\"compensation_error\": {\"mean\": null")) << run.out;
  // The report's pictures: the texture sent as it is reaches the object through the
  // projector's response (gamma 2.2 in this world) and V, so it lands far darker
  // than the target; the loop's very first frame already divides both out. The
  // compensated frame is therefore nearer the target whatever the loop's rate.
  EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path("run") + "/compensation.png"));
  EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path("run") + "/compensation_error.png"));
  const double before = json_number(run.out, "uncompensated"), after = json_number(run.out, "compensated");
  EXPECT_GT(before, 0) << run.out;
  EXPECT_GT(after, 0) << run.out;
  EXPECT_LT(after, before) << run.out;
}

TEST(CalibrateRigCli, RefusesWhatCannotBeCalibratedOrWritten) {
  ScratchDir tmp("fabmark_calibrate_rig_bad_");
  // An output that cannot be written: said before any device is driven further.
  auto r = run_fabmark("calibrate rig -o /nonexistent-dir/rig.yaml --views 4 --projector-poses 3");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out, "fabmark calibrate rig: /nonexistent-dir/rig.yaml: the folder /nonexistent-dir does not exist\n");
  // A projector too dim for the room: V at 1 % of the paper rig's, the room light
  // 20 times brighter. The board is seen by room light; the Gray code is not.
  rig::RigFile dim = rig::perfect_rig_file(rig::VirtualWorld::paper_default());
  dim.virtual_world->radiometry.V *= 0.01;
  dim.virtual_world->radiometry.E = Eigen::Vector3d(0.6, 0.6, 0.6);
  ASSERT_TRUE(rig::write_rig_file(tmp.path("dim.yaml"), dim));
  r = run_fabmark("calibrate rig --rig " + tmp.path("dim.yaml") + " -o " + tmp.path("out.yaml") +
                  " --views 4 --projector-poses 3");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "Gray code decoded on")) << r.out;
  EXPECT_TRUE(has(r.out, "raise the projector")) << r.out;
  // The cameras' step was saved before the failure.
  auto saved = rig::read_rig_file(tmp.path("out.yaml"));
  ASSERT_TRUE(saved) << saved.status().c_str();
  EXPECT_TRUE(saved->ir_left && saved->ir_right && saved->rgb);
  EXPECT_FALSE(saved->radiometry.has_value());
  r = run_fabmark("calibrate rig --views 2 -o " + tmp.path("x.yaml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "--views")) << r.out;
  // `eval calibration` scores only a complete file calibrated on the virtual rig:
  // the dim rig's file has its cameras but no projector, the board's file no world.
  r = run_fabmark("eval calibration --views 2 --out " + tmp.path("eval"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "--views")) << r.out;
  r = run_fabmark("eval calibration --calibrated " + tmp.path("out.yaml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "was not calibrated to the end")) << r.out;
  const std::string board = std::string(FABMARK_TEST_DATA) + "/../../toolchain/board/rig.yaml";
  r = run_fabmark("eval calibration --calibrated " + board);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "has no virtual: section")) << r.out;
  r = run_fabmark("eval calibration --calibrated " + tmp.path("out.yaml") + " --views 5");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "--views has no effect with --calibrated")) << r.out;
}

// `eval calibration` calibrates as `calibrate rig` does (the test above) and then
// scores the file it wrote; here it scores the file the suite's calibration wrote
// (`calibrate rig --cached`, the fixture every integration test waits for), by the
// same code, without calibrating the virtual rig a third time.
TEST(CalibrateRigCli, EvalCalibrationScoresTheMeasuredRigAgainstTheTruth) {
  const auto cached = run_fabmark("calibrate rig --cached", false);
  ASSERT_EQ(cached.status, 0) << cached.out;
  const std::string rig = cached.out.substr(0, cached.out.find('\n'));
  const auto r = run_fabmark("eval calibration --json --calibrated " + rig + " --seconds 1", false);
  ASSERT_EQ(r.status, 0) << r.out;
  // The cached calibration's views (12 by default, at least the 4 it needs) and no
  // calibration time: the file was written before.
  EXPECT_GE(json_number(r.out, "views"), 4) << r.out;
  EXPECT_TRUE(has(r.out, "\"seconds\": null")) << r.out;
  for (const char* key : {"\"cameras\"", "\"fx_error_pct\"", "\"cy_error_px\"", "\"baseline_error_pct\"",
                          "\"rotation_error_deg\"", "\"projector\"", "\"reprojection_px\"", "\"map_error_px\"",
                          "\"misregistration_mm\"", "\"calibrated\"", "\"perfect\""})
    EXPECT_TRUE(has(r.out, key)) << key << r.out;
  // The targets: baseline within 0.2 %, cross-hairs on the object within
  // 1 mm (the paper reports 0.8-1.4 mm).
  EXPECT_LT(std::abs(json_number(r.out, "baseline_error_pct")), 0.2) << r.out;
  const auto mis = r.out.find("\"misregistration_mm\"");
  const double calibrated = json_number(r.out, "calibrated", mis);
  EXPECT_GE(calibrated, 0) << r.out;
  EXPECT_LT(calibrated, 1.0) << r.out;
  // The cross-hairs are scored when shown as well, without and with the prediction.
  for (const char* key : {"\"misregistration_shown_mm\"", "\"misregistration_shown_predicted_mm\""}) {
    const auto at = r.out.find(key);
    ASSERT_NE(at, std::string::npos) << key << r.out;
    EXPECT_GE(json_number(r.out, "calibrated", at), 0) << key << r.out;
  }
  // Decoding quantises to whole projector pixels: the map's mean error against the
  // true coaxial projection cannot be below ~0.38 px minus blur's smoothing, nor
  // much above it when the decoding is right.
  const double map = json_number(r.out, "map_error_px");
  EXPECT_GT(map, 0.1) << r.out;
  EXPECT_LT(map, 0.8) << r.out;
}

}  // namespace
}  // namespace fabmark
