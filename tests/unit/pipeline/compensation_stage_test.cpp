// SPDX-License-Identifier: MIT
// The appliance's compensation stage on the paper rig, closed through the virtual
// rig's RGB camera: the projector frame it writes (XRGB8888) is captured and
// handed back, as the loop does. The stage gets what the appliance would: a pose
// with a tracker-sized error and V, E calibrated from noisy captures. Checks that
// the loop's first and converged errors stay within what the method can reach
// (a budget computed per pixel from the rig's models, below), iteration 2 within
// 10% of the last, that the printed prior reaches the compensator (a lower first
// error than without a layout, by what the budget predicts), black on a neutral
// frame, and no heap allocation in project() and observe() once running (this
// binary counts them).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/spread.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/render/surface_renderer.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/allocation_counter.hpp"
#include "tests/unit/compensation/synthetic_rig.hpp"

namespace fabmark::pipeline {
namespace {

// The pose the stage is handed: the true pose moved by 0.3 mm across the RGB
// camera's view and turned by 0.05 degrees about the object's centre. That is
// between two and three times the tracker's mean marker error on the virtual rig
// (0.11-0.13 mm on the cone, `fabmark eval pose --objects cone --quick`) and inside
// the paper's 0.5 mm target: an error the appliance can be given. At 700 mm and
// f = 3600 px it moves the target about 1.5 px on the image.
constexpr double kPoseErrorMm = 0.3;
constexpr double kPoseErrorDeg = 0.05;
// The object's base colour in the virtual world; the stage assumes white (A(0) = 1).
const Eigen::Vector3f kBaseColour(0.95f, 0.93f, 0.9f);

// V and E as the appliance measures them: the five uniform projections on a white
// plane at the calibration distance, captured with sensor noise, at 200 of 255
// (the paper rig's full white clips green there; as `fabmark eval compensation`).
compensation::ColourMixing measured_mixing(const rig::VirtualWorld& rig) {
  const double d = rig.radiometry.reference_distance_mm;
  const auto white = compensation::testing::plane(rig, d, [](float, float) { return 1.f; });
  auto camera = *sim::RgbCapture::create(rig, 5);
  compensation::ColourMixingOptions options;
  options.level = 200;
  std::vector<cv::Mat> five;
  for (int k = 0; k < compensation::kCalibrationColours; ++k) {
    const auto p = compensation::calibration_projection(static_cast<compensation::CalibrationColour>(k), options.level);
    const cv::Mat frame(rig.projector.height, rig.projector.width, CV_8UC3, cv::Scalar(p[0], p[1], p[2]));
    cv::Mat img(rig.rgb.height, rig.rgb.width, CV_8UC3);
    sim::RgbCaptureStats stats;
    EXPECT_TRUE(camera.capture(white, Eigen::Vector3f::Ones(), frame, img, stats).is_ok());
    five.push_back(img);
  }
  auto m = compensation::calibrate_colour_mixing(five, rig.rgb, d, options);
  EXPECT_TRUE(m.is_ok()) << m.status().c_str();
  return std::move(*m);
}

struct Bench {
  // The effect-free world: the budget below is paper eq. (1) exactly as this world
  // implements it, and the stage is handed V and E measured in it. The effects of a
  // real rig the method does not model (projector response, vignetting, defocus,
  // gloss, sky light, the printer; app/sim/README.md) would each need a term of
  // their own here; `fabmark eval compensation` measures the stage in their world.
  rig::VirtualWorld rig = rig::VirtualWorld::paper_default().effect_free();
  compensation::PixelMap map = compensation::testing::geometric_map(rig);
  compensation::ColourMixing mixing = measured_mixing(rig);
  geometry::TriangleMesh cone = geometry::make_cone();
  markers::MarkerLayout layout = sim::cone_test_layout(cone);
  geometry::RigidTransform model_to_left, estimated_to_left;
  render::SurfaceBuffer surface;    // the truth the RGB camera sees
  render::SurfaceBuffer estimated;  // the model at the estimated pose, as the stage renders it

  Bench() {
    // The cone upright in front of the RGB camera at 700 mm, looked down on a
    // little (as `fabmark eval compensation` places it).
    Eigen::Matrix3d up;
    up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0)) * up;
    const geometry::RigidTransform model_to_rgb{R, Eigen::Vector3d(0, 0, 700) - R * Eigen::Vector3d(0, 0, 50)};
    model_to_left = rig.rgb_from_left.inverse() * model_to_rgb;
    const render::SceneObject object(cone, layout, markers::Appearance::naive);
    sim::VirtualRig vr(rig, object);
    vr.set_pose(model_to_left);
    surface = vr.surface(sim::CameraId::rgb);
    // The error across the RGB camera's view (its x axis) and about its y axis.
    const Eigen::Matrix3d to_left = rig.rgb_from_left.R.transpose();
    const Eigen::Vector3d centre = cone.bounds().centre().cast<double>();
    const Eigen::Matrix3d turn =
        geometry::rotation_from_axis_angle(to_left * Eigen::Vector3d(0, kPoseErrorDeg * std::numbers::pi / 180, 0));
    const Eigen::Vector3d at = model_to_left.apply(centre) + to_left * Eigen::Vector3d(kPoseErrorMm, 0, 0);
    estimated_to_left = {turn * model_to_left.R, at - turn * model_to_left.R * centre};
    render::SurfaceRenderer renderer(rig.rgb);
    renderer.render(object, rig.rgb_from_left * estimated_to_left, estimated);
  }

  CompensationStageConfig config(bool printed) const {
    CompensationStageConfig c;
    c.rgb = rig.rgb;
    c.rgb_from_left = rig.rgb_from_left;
    c.options.method = compensation::Method::proposed;
    c.options.foreshortening = true;
    if (printed) {
      c.layout = layout;
      c.appearance = markers::Appearance::naive;
    }
    return c;
  }

  PoseSample pose() const {
    PoseSample p;
    p.state = TrackState::tracking;
    p.set_pose(estimated_to_left);
    return p;
  }
};

const Bench& bench() {
  static const Bench b;
  return b;
}

// What a test's loop closes through: the scan-out buffer, the projector frame as
// RGB, the virtual RGB camera and its capture (camera seed 9: every run draws the
// same sensor noise).
struct ClosedLoop {
  explicit ClosedLoop(const Bench& b)
      : xrgb(static_cast<std::size_t>(b.rig.projector.width * b.rig.projector.height * 4)),
        back{xrgb, b.rig.projector.width, b.rig.projector.height, 4 * b.rig.projector.width, 0},
        projector(b.rig.projector.height, b.rig.projector.width, CV_8UC3),
        capture(b.rig.rgb.height, b.rig.rgb.width, CV_8UC3),
        camera(*sim::RgbCapture::create(b.rig, 9)) {}
  std::vector<std::byte> xrgb;
  hal::BackBuffer back;
  cv::Mat projector, capture;
  sim::RgbCapture camera;
};

// The virtual RGB camera's capture of what the projector shows (XRGB8888 `xrgb`)
// on `surface`, exempt from the allocation count (it stands in for hardware).
void capture_shown(sim::RgbCapture& camera, const render::SurfaceBuffer& surface, const std::vector<std::byte>& xrgb,
                   cv::Mat& projector, cv::Mat& capture) {
  const AllocationCounter::Exempt exempt;
  // XRGB8888 (B, G, R, X in memory) -> RGB by hand: cv::cvtColor may run on
  // OpenCV's worker threads, whose allocations this thread's exemption misses.
  for (int i = 0; i < projector.cols * projector.rows; ++i) {
    auto* o = projector.ptr<std::uint8_t>() + 3 * i;
    const auto* s = reinterpret_cast<const std::uint8_t*>(xrgb.data()) + 4 * i;
    o[0] = s[2], o[1] = s[1], o[2] = s[0];
  }
  sim::RgbCaptureStats cs;
  EXPECT_TRUE(camera.capture(surface, kBaseColour, projector, capture, cs).is_ok());
}

// Capture t as the camera delivers it: exposed 10 ms from 1 ms after the vblank.
hal::FrameView rgb_frame(const cv::Mat& capture, MonoNs vblank, int t) {
  return {std::span<const std::byte>(reinterpret_cast<const std::byte*>(capture.data), capture.total() * 3),
          capture.cols,
          capture.rows,
          3 * capture.cols,
          hal::PixelFormat::rgb24,
          vblank + 1'000'000,
          10'000'000,
          static_cast<std::uint32_t>(t),
          0};
}

// Projects, captures what the projector showed, observes: `frames` times. Returns
// the stage's error after each frame; `allocations` counts those of the stage
// from the second frame on (the virtual camera's own work is exempt).
std::vector<double> run_loop(CompensationStage& stage, int frames, std::uint64_t* allocations) {
  const Bench& b = bench();
  ClosedLoop loop(b);
  auto& [xrgb, back, projector, capture, camera] = loop;
  std::vector<double> errors;
  errors.reserve(static_cast<std::size_t>(frames));  // the test's own bookkeeping allocates nothing either
  for (int t = 0; t < frames; ++t) {
    if (t == 1) AllocationCounter::start();
    // 60 Hz vblanks; the camera exposes 10 ms from 1 ms after each, so each capture
    // pairs with the frame just shown (the timing tests are the appliance's).
    const MonoNs vblank = 1'000'000'000 + t * 16'666'667;
    stage.project(b.pose(), false, back);
    stage.presented(vblank);
    capture_shown(camera, b.surface, xrgb, projector, capture);
    stage.observe(rgb_frame(capture, vblank, t));
    errors.push_back(stage.last_error());
  }
  if (allocations != nullptr) *allocations = AllocationCounter::stop();
  return errors;
}

// What the method can reach, per camera pixel the stage scores (the model at the
// estimated pose, with a projector pixel), in levels (0-255, mean of R, G, B):
//   reach  the compensation done exactly, with the true V and E and the stage's
//          d(t) and cos from the estimated pose: P = V^-1 ((C / A - E) (d(t) / d)^2
//          / max(cos, min_cos)) clamped to [0, 1] (the projector's range: the
//          compensation's clipping), the capture A_true ((d / d_true)^2 cos_true V P
//          + E) clipped at full scale; A is what the stage assumes (A(0): white
//          times the printed prior) or, converged, the true A. Pixels of the
//          estimated silhouette that the true object does not cover see black:
//          the pose error's share.
//   noise  the sensor's mean absolute noise at that capture level: SD =
//          sqrt(read^2 + shot^2 level) (the rig's rgb_sensor), with the 8-bit
//          quantisation's 1/12 level^2, times sqrt(2/pi); converged, the last
//          capture's noise is in A too (eq. (4) divides by it), so twice the
//          variance; plus the projector's own 8-bit step (1/12 of a P level, times
//          the pixel's gain A V (d / d_true)^2 cos).
//   blur   what a per-pixel compensation cannot undo: the reachable image against
//          itself blurred by the projector's PSF (0.7 projector px, in camera px
//          scaled by the focal lengths) and the camera's (0.5 px), at the marker
//          edges and the silhouette.
// Each is an upper bound on its share (|a + b| <= |a| + |b| per pixel), so the
// stage's error must stay below their sum.
struct Budget {
  double reach = 0, noise = 0, blur = 0;
  [[nodiscard]] double total() const { return reach + noise + blur; }
};

Budget budget(const Bench& b, const cv::Mat& target, bool printed, bool converged) {
  const auto& rad = b.rig.radiometry;
  const auto& sensor = b.rig.rgb_sensor;
  const Eigen::Matrix3f V = rad.V.cast<float>(), Vinv = V.inverse();
  const Eigen::Vector3f E = rad.E.cast<float>();
  const auto d_ref = static_cast<float>(rad.reference_distance_mm);
  const float min_cos = compensation::CompensatorOptions{}.min_cos;
  const int w = b.rig.rgb.width, h = b.rig.rgb.height;
  cv::Mat reached(h, w, CV_32FC3, cv::Scalar::all(0));
  std::vector<std::size_t> scored;
  Budget out;
  for (std::size_t i = 0; i < static_cast<std::size_t>(w) * static_cast<std::size_t>(h); ++i) {
    const float dt = b.estimated.distance[i];
    if (!b.estimated.covered(i) || !(dt > 0 && std::isfinite(dt)) || b.map.projector_of_camera[i] < 0) continue;
    scored.push_back(i);
    const auto* t = target.ptr<std::uint8_t>() + 3 * i;
    const Eigen::Vector3f C(t[0] / 255.f, t[1] / 255.f, t[2] / 255.f);
    Eigen::Vector3f X = Eigen::Vector3f::Zero(), gain = Eigen::Vector3f::Zero();
    if (b.surface.covered(i)) {
      const Eigen::Vector3f a_true = b.surface.albedo_visible[i] * kBaseColour;
      const Eigen::Vector3f a =
          converged ? a_true : Eigen::Vector3f::Constant(printed ? b.estimated.albedo_visible[i] : 1.f);
      const float assumed = (d_ref / dt) * (d_ref / dt) * std::max(b.estimated.cos_incidence[i], min_cos);
      const float d_true = b.surface.distance[i];
      const float actual = (d_ref / d_true) * (d_ref / d_true) * std::max(b.surface.cos_incidence[i], 0.f);
      const Eigen::Vector3f P =
          (Vinv * ((C.array() / a.array().max(1e-3f)).matrix() - E) / assumed).cwiseMax(0.f).cwiseMin(1.f);
      X = (a_true.array() * (actual * (V * P) + E).array()).matrix().cwiseMin(1.f);
      gain = actual * a_true.cwiseProduct(V.diagonal());
    }
    auto* r = reached.ptr<float>() + 3 * i;
    for (int ch = 0; ch < 3; ++ch) {
      r[ch] = X[ch];
      out.reach += std::abs(C[ch] - X[ch]) * 255 / 3;
      const double level = 255.0 * X[ch];
      const double camera =
          sensor.read_noise * sensor.read_noise + sensor.shot_noise * sensor.shot_noise * level + 1.0 / 12;
      const double variance = (converged ? 2 : 1) * camera + gain[ch] * gain[ch] / 12;
      out.noise += std::sqrt(2 / std::numbers::pi) * std::sqrt(variance) / 3;
    }
  }
  const double psf = rad.projector_psf_sigma_px * b.rig.rgb.fx / b.rig.projector.fx;
  const double sigma = std::sqrt(psf * psf + sensor.blur_sigma_px * sensor.blur_sigma_px);
  cv::Mat blurred;
  cv::GaussianBlur(reached, blurred, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  for (std::size_t i : scored)
    for (int ch = 0; ch < 3; ++ch)
      out.blur += std::abs(blurred.ptr<float>()[3 * i + ch] - reached.ptr<float>()[3 * i + ch]) * 255 / 3;
  const auto n = static_cast<double>(std::max<std::size_t>(1, scored.size()));
  out.reach /= n, out.noise /= n, out.blur /= n;
  return out;
}

TEST(CompensationStage, ConvergesThroughTheStageWithThePrintedPriorAndAllocatesNothing) {
  const Bench& b = bench();
  auto printed = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(printed.is_ok()) << printed.status().c_str();
  std::uint64_t allocations = 1;
  const std::vector<double> e = run_loop(**printed, 6, &allocations);
  auto blank = CompensationStage::create(b.cone, b.map, b.mixing, b.config(false));
  ASSERT_TRUE(blank.is_ok());
  const std::vector<double> e0 = run_loop(**blank, 2, nullptr);
  std::printf("error per frame, printed prior:");
  for (double v : e) std::printf(" %.2f", v);
  std::printf("; no layout: %.2f %.2f\n", e0[0], e0[1]);
  const Budget first = budget(b, (*printed)->target(), true, false);
  const Budget last = budget(b, (*printed)->target(), true, true);
  const Budget first_blank = budget(b, (*blank)->target(), false, false);
  std::printf(
      "budget, first frame: reach %.2f noise %.2f blur %.2f = %.2f; converged: %.2f %.2f %.2f = %.2f; "
      "first without layout: reach %.2f, total %.2f\n",
      first.reach, first.noise, first.blur, first.total(), last.reach, last.noise, last.blur, last.total(),
      first_blank.reach, first_blank.total());
  EXPECT_LT(e[0], first.total());
  EXPECT_LT(e.back(), last.total());
  // Iteration 2 within 10% of the last: the paper's target for the proposed method
  // (compensation README), which the printed A(0) makes hold on sharp markers. The
  // last here is frame 6, not 15, so this is if anything looser than the target.
  EXPECT_LT(e[1], 1.1 * e.back());
  // The layout's markers reached A(0): the first frame must gain at least what the
  // reach budget says the prior is worth (with A(0) = 1 the stage projects evenly
  // over the markers; with the prior it lights them up to the projector's range).
  // Both runs draw the same sensor noise (camera seed 9), so no allowance for it.
  EXPECT_LT(e[0], e0[0] - (first_blank.reach - first.reach));
  EXPECT_EQ(allocations, 0u);
}

// Two objects in one frame: the cone and a cylinder beside it, each at its own
// pose, compensated together through the virtual RGB camera of a world holding
// both. Each object's error (scored on its own pixels, the world's owner plane) is
// the error a stage made for it alone reaches on the same pixels within 10 %
// (per-pixel compensation: sharing the frame must not cost either object; the
// margin is for the sensor noise, drawn along a different region), both converge
// from their first frame, and the frame path allocates nothing with two objects.
struct TwoObjects {
  const Bench& b = bench();
  geometry::TriangleMesh cylinder = geometry::make_cylinder(30, 70, 96);
  markers::MarkerLayout cylinder_layout;
  geometry::RigidTransform cone_to_left, cylinder_to_left;
  TwoObjects() {
    markers::SpreadConfig c;
    c.markers = 10;
    c.size_mm = 10;
    cylinder_layout = *markers::spread_markers(cylinder, "cylinder", c);
    // Side by side across the RGB camera's view at 700 mm (its half-width there is
    // 124 mm): the cone 65 mm to the left, the cylinder 65 mm to the right.
    Eigen::Matrix3d up;
    up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0)) * up;
    const auto at = [&](const geometry::TriangleMesh& mesh, double x) {
      const geometry::RigidTransform to_rgb{R, Eigen::Vector3d(x, 0, 700) - R * mesh.bounds().centre().cast<double>()};
      return b.rig.rgb_from_left.inverse() * to_rgb;
    };
    cone_to_left = at(b.cone, -65);
    cylinder_to_left = at(cylinder, 65);
  }
  static PoseSample sample(const geometry::RigidTransform& p) {
    PoseSample s;
    s.state = TrackState::tracking;
    s.set_pose(p);
    return s;
  }
};

// Runs `frames` frames of `stage` over the world `world` (its RGB view is the
// truth); returns each object's error after the last frame and after the first,
// scored where the world shows object k (owner; k = 0 where it has none).
struct ObjectErrors {
  std::vector<double> first, last;
};
ObjectErrors run_world(CompensationStage& stage, std::span<const PoseSample> poses, sim::VirtualRig& world,
                       std::size_t objects, int frames, std::uint64_t* allocations) {
  const Bench& b = bench();
  ClosedLoop loop(b);
  auto& [xrgb, back, projector, capture, camera] = loop;
  const render::SurfaceBuffer& truth = world.surface(sim::CameraId::rgb);
  const auto owner = world.owner(sim::CameraId::rgb);
  ObjectErrors out;
  const auto score = [&](std::vector<double>& into) {
    std::vector<double> sum(objects, 0);
    std::vector<long> n(objects, 0);
    const cv::Mat& target = stage.target();
    for (std::size_t i = 0; i < static_cast<std::size_t>(capture.total()); ++i) {
      if (!truth.covered(i) || b.map.projector_of_camera[i] < 0) continue;
      const std::size_t k = i < owner.size() ? owner[i] : 0;
      const auto* c = capture.ptr<std::uint8_t>() + 3 * i;
      const auto* t = target.ptr<std::uint8_t>() + 3 * i;
      if (t[0] == 0 && t[1] == 0 && t[2] == 0) continue;  // the estimated silhouette's edge
      sum[k] += (std::abs(c[0] - t[0]) + std::abs(c[1] - t[1]) + std::abs(c[2] - t[2])) / 3.0;
      ++n[k];
    }
    for (std::size_t k = 0; k < objects; ++k) into.push_back(n[k] > 0 ? sum[k] / static_cast<double>(n[k]) : -1);
  };
  for (int t = 0; t < frames; ++t) {
    if (t == 1) AllocationCounter::start();
    const MonoNs vblank = 1'000'000'000 + t * 16'666'667;
    stage.project_objects(poses, false, back);
    stage.presented(vblank);
    capture_shown(camera, truth, xrgb, projector, capture);
    stage.observe(rgb_frame(capture, vblank, t));
    if (t == 0) {
      const AllocationCounter::Exempt exempt;
      score(out.first);
    }
  }
  if (allocations != nullptr) *allocations = AllocationCounter::stop();
  score(out.last);
  return out;
}

TEST(CompensationStage, TwoObjectsAreCompensatedInOneFrameAsWellAsEachAlone) {
  const TwoObjects two;
  const Bench& b = two.b;
  const render::SceneObject cone(b.cone, b.layout, markers::Appearance::naive);
  const render::SceneObject cylinder(two.cylinder, two.cylinder_layout, markers::Appearance::naive);
  // Together.
  sim::VirtualRig both(b.rig, cone);
  both.set_pose(two.cone_to_left);
  both.set_pose(both.add_object(cylinder), two.cylinder_to_left);
  CompensationStageConfig config = b.config(true);
  config.further.push_back({two.cylinder, two.cylinder_layout});
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, config);
  ASSERT_TRUE(stage.is_ok()) << stage.status().c_str();
  const std::array<PoseSample, 2> poses{TwoObjects::sample(two.cone_to_left), TwoObjects::sample(two.cylinder_to_left)};
  std::uint64_t allocations = 1;
  const ObjectErrors together = run_world(**stage, poses, both, 2, 6, &allocations);
  // Each alone, on its own stage and world.
  sim::VirtualRig cone_world(b.rig, cone), cylinder_world(b.rig, cylinder);
  cone_world.set_pose(two.cone_to_left);
  cylinder_world.set_pose(two.cylinder_to_left);
  auto cone_stage = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  CompensationStageConfig cylinder_config = b.config(true);
  cylinder_config.layout = two.cylinder_layout;
  auto cylinder_stage = CompensationStage::create(two.cylinder, b.map, b.mixing, cylinder_config);
  ASSERT_TRUE(cone_stage.is_ok() && cylinder_stage.is_ok());
  const ObjectErrors cone_alone = run_world(**cone_stage, std::span(&poses[0], 1), cone_world, 1, 6, nullptr);
  const ObjectErrors cylinder_alone =
      run_world(**cylinder_stage, std::span(&poses[1], 1), cylinder_world, 1, 6, nullptr);
  std::printf("together: cone %.2f -> %.2f, cylinder %.2f -> %.2f; alone: cone %.2f, cylinder %.2f\n",
              together.first[0], together.last[0], together.first[1], together.last[1], cone_alone.last[0],
              cylinder_alone.last[0]);
  ASSERT_EQ(together.last.size(), 2u);
  ASSERT_GT(together.last[1], 0) << "the cylinder was not drawn";
  EXPECT_LT(together.last[0], 1.1 * cone_alone.last[0]);
  EXPECT_LT(together.last[1], 1.1 * cylinder_alone.last[0]);
  EXPECT_LT(together.last[0], together.first[0]);
  EXPECT_LT(together.last[1], together.first[1]);
  EXPECT_EQ(allocations, 0u);
}

TEST(CompensationStage, NeutralFrameIsBlack) {
  const Bench& b = bench();
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(stage.is_ok());
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4), std::byte{0x55});
  const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
  (*stage)->project(b.pose(), false, back);
  std::size_t lit = 0;
  for (std::size_t i = 0; i < xrgb.size(); i += 4) lit += (xrgb[i] != std::byte{0}) ? 1 : 0;
  EXPECT_GT(lit, 50000u);  // the cone is lit
  (*stage)->project(b.pose(), true, back);
  for (std::size_t i = 0; i < xrgb.size(); ++i) ASSERT_EQ(xrgb[i], std::byte{0}) << "byte " << i;
}

// The stage writes only the columns a frame lights and those the scan-out buffer
// held light in (lit_rows.hpp). Whatever the object does (moves across the view,
// drops to a neutral frame, comes back) each of two flipping buffers must hold
// exactly what a full conversion of the frame gives: byte for byte the buffer of
// an identical stage that writes every pixel (an index it cannot track).
TEST(CompensationStage, ScanOutBuffersHoldWhatAFullCopyWould) {
  const Bench& b = bench();
  auto tracked = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  auto full = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(tracked.is_ok() && full.is_ok());
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  const auto bytes = static_cast<std::size_t>(pw * ph * 4);
  std::vector<std::byte> flip[2] = {std::vector<std::byte>(bytes, std::byte{0x55}),
                                    std::vector<std::byte>(bytes, std::byte{0xaa})};
  std::vector<std::byte> whole(bytes);
  const hal::BackBuffer whole_back{whole, pw, ph, 4 * pw, -1};
  const Eigen::Vector3d across = b.rig.rgb_from_left.R.transpose() * Eigen::Vector3d(1, 0, 0);
  for (int k = 0; k < 10; ++k) {
    // 15 mm a frame across the view (tens of projector columns), neutral at frame 5.
    PoseSample pose = b.pose();
    geometry::RigidTransform moved = pose.pose();
    moved.t += across * (15.0 * (k < 5 ? k : 9 - k));
    pose.set_pose(moved);
    const bool neutral = k == 5;
    const hal::BackBuffer back{flip[k % 2], pw, ph, 4 * pw, k % 2};
    (*tracked)->project(pose, neutral, back);
    (*full)->project(pose, neutral, whole_back);
    ASSERT_EQ(std::memcmp(flip[k % 2].data(), whole.data(), bytes), 0) << "frame " << k;
  }
}

// A texture chosen while running shows at the next frame, without a heap
// allocation on the frame path: the target is then the new texture rendered on
// the same model (every lit target pixel one of the checker's two colours).
TEST(CompensationStage, ATextureChosenWhileRunningShowsAtTheNextFrame) {
  const Bench& b = bench();
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(stage.is_ok());
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4));
  const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
  (*stage)->project(b.pose(), false, back);
  const cv::Mat rainbow = (*stage)->target().clone();
  compensation::SurfaceTexture checker;
  checker.pattern = compensation::Pattern::checker;
  ASSERT_TRUE((*stage)->choose_texture(checker).is_ok());
  EXPECT_EQ((*stage)->texture().pattern, compensation::Pattern::rainbow);  // not before the next frame
  AllocationCounter::start();
  (*stage)->project(b.pose(), false, back);
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  EXPECT_EQ((*stage)->texture().pattern, compensation::Pattern::checker);
  const cv::Mat& t = (*stage)->target();
  const auto dark = static_cast<std::uint8_t>(checker.low * 255 + 0.5f);
  const auto light = static_cast<std::uint8_t>(checker.high * 255 + 0.5f);
  std::size_t lit = 0, changed = 0, dark_count = 0;
  for (std::size_t i = 0; i < t.total(); ++i) {
    const std::uint8_t* p = t.data + 3 * i;
    if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;  // no surface
    ++lit;
    ASSERT_TRUE((p[0] == dark && p[1] == dark && p[2] == dark) || (p[0] == light && p[1] == light && p[2] == light))
        << "pixel " << i << ": " << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
    dark_count += p[0] == dark ? 1 : 0;
    changed += std::memcmp(p, rainbow.data + 3 * i, 3) != 0 ? 1 : 0;
  }
  EXPECT_GT(lit, 50000u);
  EXPECT_GT(changed, lit / 2);
  // Both squares show (12 mm squares on a cone 100 mm across).
  EXPECT_GT(dark_count, lit / 5);
  EXPECT_LT(dark_count, 4 * lit / 5);
}

// Compensation off (the control page's switch): the projector shows the target as
// it is, each projector pixel the target of its camera pixel through the measured
// map: exactly what compensation::camera_to_projector makes of the target (the
// report's "projected as it is"), byte for byte, with nothing allocated. ShownLook
// says so from that frame on; switched back on, the frame is compensated again.
TEST(CompensationStage, WithCompensationOffTheTargetIsProjectedAsItIs) {
  const Bench& b = bench();
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(stage.is_ok());
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4));
  const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
  (*stage)->project(b.pose(), false, back);
  ShownLook shown;
  ASSERT_TRUE((*stage)->shown(shown));
  EXPECT_TRUE(shown.compensating);
  (*stage)->set_compensating(false);
  AllocationCounter::start();
  (*stage)->project(b.pose(), false, back);
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  ASSERT_TRUE((*stage)->shown(shown));
  EXPECT_FALSE(shown.compensating);
  EXPECT_EQ(shown.since_frame, 1u);
  auto as_is = compensation::camera_to_projector((*stage)->target(), b.map);
  ASSERT_TRUE(as_is.is_ok());
  std::size_t lit = 0, differ = 0;
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const std::uint8_t* want = as_is->ptr<std::uint8_t>(y) + 3 * x;                           // R, G, B
      const auto* got = reinterpret_cast<const std::uint8_t*>(xrgb.data()) + 4 * (y * pw + x);  // B, G, R, X
      lit += want[0] + want[1] + want[2] > 0 ? 1 : 0;
      differ += got[2] != want[0] || got[1] != want[1] || got[0] != want[2] ? 1 : 0;
    }
  EXPECT_GT(lit, 50000u);
  EXPECT_EQ(differ, 0u);
  (*stage)->set_compensating(true);
  (*stage)->project(b.pose(), false, back);
  std::size_t compensated_differ = 0;
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < pw; ++x) {
      const std::uint8_t* want = as_is->ptr<std::uint8_t>(y) + 3 * x;
      const auto* got = reinterpret_cast<const std::uint8_t*>(xrgb.data()) + 4 * (y * pw + x);
      compensated_differ += got[2] != want[0] || got[1] != want[1] || got[0] != want[2] ? 1 : 0;
    }
  // P = (d(t)/d)^2 V^-1 (A^-1 C - E) is not C on the surface.
  EXPECT_GT(compensated_differ, lit / 2);
  ASSERT_TRUE((*stage)->shown(shown));
  EXPECT_TRUE(shown.compensating);
  EXPECT_EQ(shown.since_frame, 2u);
}

// A picture shown on the cone through its texture coordinates (make_cone's
// unwrap: v = z / height): the image's upper half red, its lower half blue, so
// the cone's upper half is red and its lower half blue in the target, each in
// [low, high]. At about 0.2 mm a pixel the image's 64 rows are 1.6 mm of height
// each (magnified, level 0): only the pixels within a texel of z = 50 mm mix the
// two, a few per cent of the side. project() allocates nothing with an image.
TEST(CompensationStage, APictureShowsOnTheConeThroughItsTextureCoordinates) {
  const Bench& b = bench();
  const std::string path = ::testing::TempDir() + "/cone_picture.png";
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));        // BGR: red
  img(cv::Rect(0, 32, 64, 32)).setTo(cv::Scalar(255, 0, 0));  // the lower half blue
  ASSERT_TRUE(image::write_image(path, img).is_ok());
  auto library = std::make_shared<compensation::TextureLibrary>();
  auto slot = library->load(path);
  ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
  CompensationStageConfig config = b.config(true);
  config.texture.image = static_cast<std::int8_t>(*slot);
  config.textures = library;
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, config);
  ASSERT_TRUE(stage.is_ok()) << stage.status().c_str();
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4));
  const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
  (*stage)->project(b.pose(), false, back);
  AllocationCounter::start();
  (*stage)->project(b.pose(), false, back);
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  const compensation::SurfaceTexture& tex = (*stage)->texture();
  const auto lo = static_cast<int>(std::lround(tex.low * 255)), hi = static_cast<int>(std::lround(tex.high * 255));
  const cv::Mat& t = (*stage)->target();
  std::size_t lit = 0, red = 0, blue = 0, red_above_blue = 0, pairs = 0;
  const auto is = [&](const std::uint8_t* p, int r, int g, int bl) {
    return std::abs(p[0] - r) <= 1 && std::abs(p[1] - g) <= 1 && std::abs(p[2] - bl) <= 1;
  };
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const std::uint8_t* p = t.ptr<std::uint8_t>(y) + 3 * x;
      if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;  // no surface
      ++lit;
      red += is(p, hi, lo, lo) ? 1 : 0;
      blue += is(p, lo, lo, hi) ? 1 : 0;
      // Up the image is up the cone here (looked down on a little): a red pixel
      // 40 rows above a blue one, never the other way round.
      if (y >= 40 && is(p, lo, lo, hi)) {
        const std::uint8_t* above = t.ptr<std::uint8_t>(y - 40) + 3 * x;
        if (is(above, hi, lo, lo) || is(above, lo, lo, hi)) {
          ++pairs;
          red_above_blue += is(above, hi, lo, lo) ? 1 : 0;
        }
      }
    }
  EXPECT_GT(lit, 50000u);
  EXPECT_GT(red, lit / 5);
  EXPECT_GT(blue, lit / 5);
  EXPECT_LT(lit - red - blue, lit / 20);
  ASSERT_GT(pairs, 0u);
  for (std::size_t i = 0; i < t.total(); ++i) {
    const std::uint8_t* p = t.data + 3 * i;
    if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;
    ASSERT_TRUE(p[0] >= lo - 1 && p[0] <= hi + 1 && p[1] >= lo - 1 && p[1] <= hi + 1 && p[2] >= lo - 1 &&
                p[2] <= hi + 1)
        << "pixel " << i;
  }
  EXPECT_GT(red_above_blue, 0u);
}

// The cone's seam (u = 0 | 1, at model +x) turned to face the camera, with a
// picture red for u < 0.5 and blue for u >= 0.5: either side of the seam is one
// colour (bilinear neighbours are clamped at the picture's edges). A level of
// detail taken from the UV jump across the seam (a whole picture's width) would
// sample the 1 x 1 level there, the mean purple; the step is taken through each
// pixel's own triangle's map, so every lit pixel is pure red or pure blue.
TEST(CompensationStage, TheConesSeamShowsNoFilteringSeam) {
  const Bench& b = bench();
  const std::string path = ::testing::TempDir() + "/seam_picture.png";
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));        // BGR: red
  img(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(255, 0, 0));  // the right half blue
  ASSERT_TRUE(image::write_image(path, img).is_ok());
  auto library = std::make_shared<compensation::TextureLibrary>();
  auto slot = library->load(path);
  ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
  CompensationStageConfig config = b.config(false);
  config.texture.image = static_cast<std::int8_t>(*slot);
  config.textures = library;
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, config);
  ASSERT_TRUE(stage.is_ok()) << stage.status().c_str();
  // The bench looks along model +y: turning the cone -90 degrees about z brings +x round to face it.
  const geometry::RigidTransform turn{geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, -std::numbers::pi / 2)),
                                      Eigen::Vector3d::Zero()};
  PoseSample pose = b.pose();
  pose.set_pose(b.estimated_to_left * turn);
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4));
  (*stage)->project(pose, false, hal::BackBuffer{xrgb, pw, ph, 4 * pw, 0});
  const compensation::SurfaceTexture& tex = (*stage)->texture();
  const auto lo = static_cast<int>(std::lround(tex.low * 255)), hi = static_cast<int>(std::lround(tex.high * 255));
  const cv::Mat& t = (*stage)->target();
  std::size_t lit = 0, red = 0, blue = 0;
  for (std::size_t i = 0; i < t.total(); ++i) {
    const std::uint8_t* p = t.data + 3 * i;
    if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;
    ++lit;
    const bool is_red = std::abs(p[0] - hi) <= 1 && std::abs(p[1] - lo) <= 1 && std::abs(p[2] - lo) <= 1;
    const bool is_blue = std::abs(p[0] - lo) <= 1 && std::abs(p[1] - lo) <= 1 && std::abs(p[2] - hi) <= 1;
    red += is_red ? 1 : 0;
    blue += is_blue ? 1 : 0;
    EXPECT_TRUE(is_red || is_blue) << "pixel " << i % t.cols << "," << i / t.cols << ": " << int(p[0]) << " "
                                   << int(p[1]) << " " << int(p[2]);
    if (!is_red && !is_blue && lit - red - blue > 20) break;  // enough said
  }
  EXPECT_GT(lit, 50000u);
  EXPECT_GT(red, lit / 5);
  EXPECT_GT(blue, lit / 5);
}

// An image on a mesh without texture coordinates is refused at creation, naming
// the image; a live change to it (or to a slot never loaded) is refused and the
// last good texture stays on the object.
TEST(CompensationStage, AnImageWithoutTextureCoordinatesIsRefusedAndTheLastGoodTextureStays) {
  const Bench& b = bench();
  const std::string path = ::testing::TempDir() + "/refused_picture.png";
  ASSERT_TRUE(image::write_image(path, cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(200))).is_ok());
  auto library = std::make_shared<compensation::TextureLibrary>();
  auto slot = library->load(path);
  ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
  geometry::TriangleMesh bare = b.cone;
  bare.corner_uvs.clear();
  CompensationStageConfig config = b.config(false);
  config.textures = library;
  compensation::SurfaceTexture picture;
  picture.image = static_cast<std::int8_t>(*slot);
  CompensationStageConfig with_picture = config;
  with_picture.texture = picture;
  const auto refused = CompensationStage::create(bare, b.map, b.mixing, with_picture);
  ASSERT_FALSE(refused.is_ok());
  EXPECT_NE(refused.status().message().find(path), std::string_view::npos) << refused.status().c_str();
  EXPECT_NE(refused.status().message().find("texture coordinates"), std::string_view::npos);

  auto stage = CompensationStage::create(bare, b.map, b.mixing, config);  // the rainbow
  ASSERT_TRUE(stage.is_ok()) << stage.status().c_str();
  const Status live = (*stage)->choose_texture(picture);
  EXPECT_FALSE(live.is_ok());
  EXPECT_NE(live.message().find(path), std::string_view::npos) << live.c_str();
  compensation::SurfaceTexture unloaded;
  unloaded.image = 5;
  EXPECT_FALSE((*stage)->choose_texture(unloaded).is_ok());
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4));
  (*stage)->project(b.pose(), false, hal::BackBuffer{xrgb, pw, ph, 4 * pw, 0});
  EXPECT_EQ((*stage)->texture().image, -1);
  EXPECT_EQ((*stage)->texture().pattern, compensation::Pattern::rainbow);
  EXPECT_GT(cv::countNonZero((*stage)->target().reshape(1)), 50000);  // still projecting the rainbow
}

}  // namespace
}  // namespace fabmark::pipeline
