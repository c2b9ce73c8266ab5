// SPDX-License-Identifier: MIT
// The virtual rig's calibration scene: the chessboard's corners, detected in what
// each virtual camera records, lie where the world's truth projects them; the
// projector's frames reach the RGB camera from the vblank on.
#include "app/sim/calibration_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "app/calibration/chessboard_detector.hpp"
#include "app/pipeline/rig_calibration.hpp"
#include "app/pipeline/rig_capture.hpp"

namespace fabmark::sim {
namespace {

struct Fixture {
  rig::VirtualWorld world = rig::VirtualWorld::paper_default();
  ChessboardTarget board;
  std::unique_ptr<CalibrationRig> rig;
  Fixture() {
    auto r = CalibrationRig::create(world, board, 10, 3);
    EXPECT_TRUE(r) << r.status().c_str();
    rig = std::move(*r);
  }
  // RMS distance between detected corners and the truth's projection, px.
  double corner_error(int camera, const cv::Mat& image) {
    const calibration::BoardSize size{board.columns, board.rows};
    auto found = calibration::find_chessboard(image, size, {}, "virtual");
    EXPECT_TRUE(found) << found.status().c_str();
    if (!found) return 1e9;
    const BoardScene scene = rig->person().scene_at(rig->now_s());
    const geometry::RigidTransform from_left = camera == 0   ? geometry::RigidTransform{}
                                               : camera == 1 ? world.ir.right_from_left
                                                             : world.rgb_from_left;
    const geometry::PinholeCamera& cam = camera == 0 ? world.ir.left : camera == 1 ? world.ir.right : world.rgb;
    const geometry::RigidTransform to_cam = from_left * *scene.board_to_left;
    const auto points = calibration::board_points(size, board.square_mm);
    double sum = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto p = cam.project(to_cam.apply(points[i]));
      sum += (*p - (*found)[i]).squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(points.size()));
  }
};

// Sub-pixel refinement (cv::cornerSubPix) of a sharp, low-noise corner is good to
// a few hundredths of a pixel, but a foreshortened corner is not symmetric in its
// 23 x 23 window and is biased by up to ~0.15 px; 0.25 px bounds that. A board
// rendered through the wrong camera model, pose or lens (the right camera's
// distortion is 0.08 at the corners: tens of pixels) is off by far more.
constexpr double kCornerPx = 0.25;

TEST(CalibrationRig, CornersLieWhereTheTruthProjectsThemInAllThreeCameras) {
  Fixture f;
  const hal::Rig rig = f.rig->rig();
  ASSERT_TRUE(rig.complete());
  ASSERT_TRUE(rig.ir_left->start());
  ASSERT_TRUE(rig.ir_right->start());
  ASSERT_TRUE(rig.rgb->start());
  ASSERT_TRUE(rig.ir->arm({}));
  ASSERT_TRUE(pipeline::show_uniform(*rig.out, {160, 160, 160}));
  for (int pose = 0; pose < 3; ++pose) {
    f.rig->person().ask(OperatorTask::hold_board, pose, f.rig->now_s());
    for (int k = 0; k < 12; ++k) {  // 1.2 s: the move (0.6 s) is over
      auto fr = pipeline::grab(*rig.ir_left, 0, false, "ir_left");
      ASSERT_TRUE(fr);
    }
    auto left = pipeline::grab(*rig.ir_left, 0, false, "ir_left");
    ASSERT_TRUE(left);
    EXPECT_LT(f.corner_error(0, left->image), kCornerPx) << "pose " << pose;
    auto right = pipeline::grab(*rig.ir_right, left->exposure_start_ns, false, "ir_right");
    ASSERT_TRUE(right);
    EXPECT_EQ(right->exposure_start_ns, left->exposure_start_ns);
    EXPECT_LT(f.corner_error(1, right->image), kCornerPx) << "pose " << pose;
    auto rgb = pipeline::grab(*rig.rgb, left->exposure_start_ns, true, "rgb");
    ASSERT_TRUE(rgb);
    EXPECT_LT(f.corner_error(2, rgb->image), kCornerPx) << "pose " << pose;
  }
}

TEST(CalibrationRig, AProjectedFrameReachesTheRgbCameraFromItsVblank) {
  Fixture f;
  const hal::Rig rig = f.rig->rig();
  ASSERT_TRUE(rig.rgb->start());
  f.rig->person().ask(OperatorTask::clear_surface, 0, f.rig->now_s());
  auto dark = pipeline::show_uniform(*rig.out, {0, 0, 0});
  ASSERT_TRUE(dark);
  auto before = pipeline::grab(*rig.rgb, *dark, true, "rgb");
  ASSERT_TRUE(before);
  auto lit = pipeline::show_uniform(*rig.out, {200, 200, 200});
  ASSERT_TRUE(lit);
  EXPECT_GT(*lit, before->exposure_start_ns);
  auto after = pipeline::grab(*rig.rgb, *lit, true, "rgb");
  ASSERT_TRUE(after);
  EXPECT_GE(after->exposure_start_ns, *lit);
  // The white surface at the reference distance: C = V P + E with P the light the
  // projector emits for 200 (its response: black + (1 - black) (200/255)^gamma) on
  // the centre pixel, against E and the projector's black with the projector dark
  // (rgb_capture.hpp). The centre pixel is on both lenses' axis (no vignetting), the
  // surface faces the camera (the room light is E) at the focal plane, and it is
  // matte card; 4 levels is the sum of a few noise SDs of the 8-bit sensor.
  const int cx = after->image.cols / 2, cy = after->image.rows / 2;
  const auto& w = f.world.radiometry;
  const double albedo = 0.9;  // BoardScene::wall_albedo
  const auto emitted = [&](double byte) {
    return w.projector_black + (1 - w.projector_black) * std::pow(byte / 255.0, w.projector_gamma);
  };
  for (int c = 0; c < 3; ++c) {
    const double expect_dark = 255 * albedo * (w.V.row(c).sum() * emitted(0) + w.E(c));
    const double expect_lit = 255 * albedo * (w.V.row(c).sum() * emitted(200) + w.E(c));
    EXPECT_NEAR(before->image.at<cv::Vec3b>(cy, cx)[c], expect_dark, 4) << "channel " << c;
    EXPECT_NEAR(after->image.at<cv::Vec3b>(cy, cx)[c], expect_lit, 4 + 0.03 * expect_lit) << "channel " << c;
  }
}

}  // namespace
}  // namespace fabmark::sim

namespace fabmark::sim {
namespace {

// An operator that says nothing to the virtual person (it never moves) and may
// ask the steps to stop.
struct SilentOperator final : pipeline::CalibrationOperator {
  bool stop = false;
  void cue(pipeline::CalibrationCue, int, const std::string&) override {}
  void status(const std::string&) override {}
  [[nodiscard]] bool cancelled() const override { return stop; }
};

TEST(RigCalibrationSteps, NoBoardEverSaysSoAndWhatToDo) {
  Fixture f;
  SilentOperator person;
  pipeline::RigCalibrationOptions options;
  options.max_frames = 20;
  auto r = pipeline::calibrate_cameras_on_rig(f.rig->rig(), person, options);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::not_found);
  EXPECT_NE(std::string(r.status().c_str()).find("in only 0 views after 20 frames"), std::string::npos)
      << r.status().c_str();
  EXPECT_NE(std::string(r.status().c_str()).find("hold the whole 9x7 board"), std::string::npos);
}

TEST(RigCalibrationSteps, AStopRequestEndsAStepAtOnce) {
  Fixture f;
  SilentOperator person;
  person.stop = true;
  auto r = pipeline::calibrate_cameras_on_rig(f.rig->rig(), person, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::cancelled);
}

// The person says "enough" (Enter on a terminal) once six views are kept: the step
// stops at the next frame, keeping at most one view more, well short of the twelve
// its coverage targets ask, and calibrates from those; the live coverage picture is
// written as views are kept.
TEST(RigCalibrationSteps, ThePersonCanSayTheViewsWillDo) {
  Fixture f;
  struct Waving final : pipeline::CalibrationOperator {
    CalibrationRig& rig;
    bool six_kept = false;
    explicit Waving(CalibrationRig& r) : rig(r) {}
    void cue(pipeline::CalibrationCue cue, int index, const std::string&) override {
      if (cue == pipeline::CalibrationCue::show_board) rig.person().ask(OperatorTask::wave_board, index, rig.now_s());
    }
    void status(const std::string& line) override { six_kept = six_kept || line.find("kept  6/") != std::string::npos; }
    [[nodiscard]] bool enough_views() override { return six_kept; }
  } person(*f.rig);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fabmark_enough_views";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  pipeline::RigCalibrationOptions options;
  options.report_dir = dir.string();
  ASSERT_EQ(options.views, 12);
  auto r = pipeline::calibrate_cameras_on_rig(f.rig->rig(), person, options);
  ASSERT_TRUE(r) << r.status().c_str();
  EXPECT_TRUE(person.six_kept);
  EXPECT_GE(r->ir_left.views, 6);
  EXPECT_LE(r->ir_left.views, 7);
  // Few views, still a calibration: the sub-pixel corners of six views fit well
  // under the 0.3 px.
  EXPECT_LT(r->ir_left.rms_px, 0.3);
  EXPECT_TRUE(std::filesystem::exists(dir / "coverage_live.png"));
  std::filesystem::remove_all(dir);
}

// The surface step alone on `world`, with the world's own cameras standing in for
// calibrated ones (these tests are about the surface step), and a person who lays
// the board on the surface and takes it away when asked.
Result<pipeline::SurfaceResult> surface_step(const rig::VirtualWorld& world, std::uint64_t seed) {
  auto made = CalibrationRig::create(world, ChessboardTarget{}, 10, seed);
  if (!made) return made.status();
  CalibrationRig& rig = **made;
  struct Person final : pipeline::CalibrationOperator {
    CalibrationRig& rig;
    explicit Person(CalibrationRig& r) : rig(r) {}
    void cue(pipeline::CalibrationCue cue, int, const std::string&) override {
      rig.person().ask(cue == pipeline::CalibrationCue::board_on_surface ? OperatorTask::board_on_surface
                                                                         : OperatorTask::clear_surface,
                       0, rig.now_s());
    }
    void status(const std::string&) override {}
  } person(rig);
  pipeline::CamerasResult cameras;
  cameras.ir_left.camera = world.ir.left;
  cameras.ir_right.camera = world.ir.right;
  cameras.ir_right.from_ir_left = world.ir.right_from_left;
  cameras.rgb.camera = world.rgb;
  cameras.rgb.from_ir_left = world.rgb_from_left;
  const hal::Rig hal = rig.rig();
  FABMARK_TRY(hal.ir_left->start());
  FABMARK_TRY(hal.ir_right->start());
  FABMARK_TRY(hal.rgb->start());
  return pipeline::calibrate_surface_on_rig(hal, person, {}, cameras);
}

// A camera that clips the white surface (V three times the paper rig's: white at
// 255 is 2.4 x 0.9 = 2.2 of full scale): the Gray code's stripes bleed, and the
// step says the camera saturates and what to lower, not that contrast is low.
// The two lenses' vignetting dims the image's corners by cos^8 of their ray
// (0.82 with the paper rig's f = 3600 px): V is raised by its inverse so the white
// is 2.2 of full scale there too, as the test's premise needs everywhere.
TEST(RigCalibrationSteps, ASaturatingCameraIsToldToLowerItsExposure) {
  rig::VirtualWorld world = rig::VirtualWorld::paper_default();
  const double corner = world.rgb.ray(Eigen::Vector2d(0, 0))->normalized().z();
  world.radiometry.V *= 3 / (rig::Vignetting::factor(corner, world.vignetting.rgb) *
                             rig::Vignetting::factor(corner, world.vignetting.projector));
  auto r = surface_step(world, 5);
  ASSERT_FALSE(r);
  EXPECT_NE(std::string(r.status().c_str()).find("saturates"), std::string::npos) << r.status().c_str();
  EXPECT_NE(std::string(r.status().c_str()).find("lower its exposure or gain"), std::string::npos);
}

// A projector with the usual sRGB-like response (gamma 2.2, black at 0.4 % of
// white): the surface step measures the exponent per channel, and V, E measured
// through the inverted response come out as the world's (relative to the white
// surface's 0.9).
TEST(RigCalibrationSteps, TheProjectorsResponseIsMeasuredAndVAndEStayLinear) {
  rig::VirtualWorld world = rig::VirtualWorld::paper_default();
  world.radiometry.projector_gamma = 2.2;
  world.radiometry.projector_black = 0.004;
  auto r = surface_step(world, 7);
  ASSERT_TRUE(r) << r.status().c_str();
  // Each normalised reading is a mean over ~10^5 pixels of an 8-bit camera dithered
  // by its 0.6-level noise: good to ~0.002 of the channel's ~180-level range. At
  // mid-grey (x = 0.5, x^2.2 = 0.22) d(gamma) = dr / (r |ln x|) is ~0.013 per 0.002:
  // 0.05 is four of those.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r->gamma(c), 2.2, 0.05) << "channel " << c;
  // Without linearising, V at level 255 would still be right but every other level
  // of the fit would be off by (L/255)^1.2: the median V would be far from the truth.
  // The white surface reflects 0.9 (BoardScene::wall_albedo). The median V over the
  // image also carries each pixel's off-axis light, cos^3 of its angle (cos of the
  // incidence, cos^2 of the longer ray), and the two lenses' vignetting, cos^4 each
  // (rig::Vignetting): the truth is V times the median of that fall-off over the
  // pixels, computed here from the camera's rays (about 0.93). 2 % is the fit's noise
  // (what the 4 % this bound had before the vignetting allowed beyond the cos^3 median).
  std::vector<double> falloff;
  for (int y = 0; y < world.rgb.height; y += 8) {
    for (int x = 0; x < world.rgb.width; x += 8) {
      const double c = world.rgb.ray(Eigen::Vector2d(x, y))->normalized().z();
      falloff.push_back(c * c * c * rig::Vignetting::factor(c, world.vignetting.rgb) *
                        rig::Vignetting::factor(c, world.vignetting.projector));
    }
  }
  std::nth_element(falloff.begin(), falloff.begin() + static_cast<std::ptrdiff_t>(falloff.size() / 2), falloff.end());
  const double median = falloff[falloff.size() / 2];
  const Eigen::Matrix3d truth = 0.9 * median * world.radiometry.V;
  EXPECT_LT((r->V - truth).norm() / truth.norm(), 0.02) << r->V << "\nmedian fall-off " << median;
  std::printf("measured gamma %.3f %.3f %.3f (fit rms %.4f), V %.2f %% off\n", r->gamma(0), r->gamma(1), r->gamma(2),
              r->response_rms, 100 * (r->V - truth).norm() / truth.norm());
}

}  // namespace
}  // namespace fabmark::sim
