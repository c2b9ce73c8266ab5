// SPDX-License-Identifier: MIT
#include "app/eval/compensation_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>

#include "app/compensation/target_appearance.hpp"
#include "app/eval/compensation_scene.hpp"
#include "app/geometry/primitives.hpp"
#include "app/pipeline/compensation_inputs.hpp"
#include "app/registration/registration.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::eval {
namespace {

IterationScore score(const cv::Mat& capture, const Truth& t) {
  IterationScore s;
  for (int k = 0; k < 3; ++k) s.error[static_cast<std::size_t>(k)] = mean_abs(capture, t.target, t.object, k);
  s.object = compare_images(capture, t.target, t.object);
  s.markers = compare_images(capture, t.target, t.markers);
  s.rest = compare_images(capture, t.target, t.rest);
  return s;
}

// The projector and the RGB camera between the stage's output and its input, as
// the loop wires them: the XRGB8888 frame the stage wrote is what the projector
// shows, and the camera's capture of it is what the stage observes next.
class ClosedLoop {
 public:
  ClosedLoop(sim::RgbCapture camera, const rig::VirtualWorld& world)
      : camera_(std::move(camera)),
        xrgb_(static_cast<std::size_t>(world.projector.width) * static_cast<std::size_t>(world.projector.height) * 4),
        back_{xrgb_, world.projector.width, world.projector.height, 4 * world.projector.width, 0},
        projector_(world.projector.height, world.projector.width, CV_8UC3),
        capture_(world.rgb.height, world.rgb.width, CV_8UC3) {}

  Status frame(pipeline::CompensationStage& stage, const pipeline::PoseSample& pose,
               const render::SurfaceBuffer& truth) {
    // A 60 Hz vblank grid; the camera exposes 10 ms from 1 ms after each vblank,
    // so each capture sees the frame just shown (the timing is the motion eval's).
    const MonoNs vblank = 1'000'000'000 + static_cast<MonoNs>(sequence_) * 16'666'667;
    stage.project(pose, false, back_);
    stage.presented(vblank);
    for (std::size_t i = 0; i < projector_.total(); ++i) {  // B, G, R, X in memory -> R, G, B
      const auto* x = reinterpret_cast<const std::uint8_t*>(xrgb_.data()) + 4 * i;
      projector_.data[3 * i] = x[2], projector_.data[3 * i + 1] = x[1], projector_.data[3 * i + 2] = x[0];
    }
    FABMARK_TRY(show(projector_, truth));
    const hal::FrameView view{
        std::span<const std::byte>(reinterpret_cast<const std::byte*>(capture_.data), capture_.total() * 3),
        capture_.cols,
        capture_.rows,
        3 * capture_.cols,
        hal::PixelFormat::rgb24,
        vblank + 1'000'000,
        10'000'000,
        sequence_++,
        0};
    stage.observe(view);
    return Status::ok();
  }
  // The projector shows `projector_rgb` (bytes as sent); the camera captures it.
  Status show(const cv::Mat& projector_rgb, const render::SurfaceBuffer& truth) {
    sim::RgbCaptureStats stats;
    FABMARK_TRY(camera_.capture(truth, kBaseColour, projector_rgb, capture_, stats));
    clipped_ = stats.clipped_pixels;
    return Status::ok();
  }
  [[nodiscard]] const cv::Mat& capture() const noexcept { return capture_; }
  [[nodiscard]] int clipped() const noexcept { return clipped_; }

 private:
  sim::RgbCapture camera_;
  std::vector<std::byte> xrgb_;
  hal::BackBuffer back_;
  cv::Mat projector_, capture_;
  std::uint32_t sequence_ = 0;
  int clipped_ = 0;
};

// The appliance's tracker on one IR pair of the world at its current pose.
Result<pipeline::PoseSample> track(sim::VirtualRig& world, registration::Registration& tracker,
                                   const markers::MarkerLayout& layout, std::uint64_t seed, TrackedPose& report) {
  cv::Mat left, right;
  world.render_ir_pair(true, seed, left, right);
  const registration::PoseEstimate& e = tracker.process(left, right);
  if (e.status != registration::PoseStatus::ok)
    return Status::error(ErrorCode::not_found,
                         "the tracker found no pose of the cone (%s; %d and %d markers detected): the object must "
                         "stand where both IR cameras see it (try another --distance)",
                         registration::to_string(e.status), e.detections_left, e.detections_right);
  double sum = 0;
  for (const auto& m : layout.markers) sum += (e.pose.apply(m.centre) - world.pose().apply(m.centre)).norm();
  report.marker_error_mm = sum / static_cast<double>(std::max<std::size_t>(1, layout.markers.size()));
  report.markers = static_cast<int>(tracker.markers_used().size());
  pipeline::PoseSample p;
  p.state = pipeline::TrackState::tracking;
  p.set_pose(e.pose);
  p.markers = report.markers;
  return p;
}

pipeline::CompensationStageConfig variant_config(const pipeline::CompensationStageConfig& shipped,
                                                 const CompensationVariant& v) {
  pipeline::CompensationStageConfig c = shipped;
  c.options.method = v.method;
  c.options.foreshortening = v.foreshortening;
  if (!v.prior) c.layout = {};  // A(0) = 1: the stage is told of no print
  return c;
}

}  // namespace

double mean3(const Rgb& e) { return (e[0] + e[1] + e[2]) / 3.0; }

Result<CompensationEval> evaluate_compensation(const rig::RigFile& rig, const std::string& rig_name,
                                               const CompensationEvalOptions& options) {
  const auto log = [&](const std::string& s) {
    if (options.log) options.log(s);
  };
  const rig::VirtualWorld world = rig::virtual_world(rig);
  auto cal = rig::appliance_calibration(rig, rig_name);
  if (!cal) return cal.status();
  auto measured = pipeline::read_measured_projection(rig, rig_name, *cal);
  if (!measured) return measured.status();
  auto camera = sim::RgbCapture::create(world, options.seed);
  if (!camera) return camera.status();
  ClosedLoop loop(std::move(*camera), world);

  CompensationEval out;
  out.distance_mm = options.distance_mm;
  out.calibration_distance_mm = cal->radiometry ? cal->radiometry->reference_distance_mm : 0;
  out.iterations = options.iterations;
  const auto cone = geometry::make_cone();
  const auto layout = sim::cone_test_layout(cone);
  registration::Registration tracker(cal->ir, layout, {});
  const int n = options.iterations;
  std::uint64_t ir_seed = 1000 * options.seed;

  for (const auto appearance :
       {markers::Appearance::naive, markers::Appearance::smoothing, markers::Appearance::covering}) {
    const std::string name = markers::to_string(appearance);
    sim::VirtualRig vr(world, render::SceneObject(cone, layout, appearance));
    vr.set_pose(cone_pose(world, options.distance_mm, options.move_start_rad, 0));
    TrackedPose tracked{appearance, false};
    tracker.reset();  // a new object: the full path, from scratch
    auto pose = track(vr, tracker, layout, ++ir_seed, tracked);
    if (!pose) return Status(pose.status()).prefix("%s, %.0f mm: ", name.c_str(), options.distance_mm);
    out.poses.push_back(tracked);
    auto truth = truth_at(vr, measured->map);
    if (!truth) return truth.status();
    const pipeline::CompensationStageConfig shipped = pipeline::compensation_stage_config(*cal, layout, appearance);

    CompensationPictures pictures{appearance, {}, {}};
    {
      constexpr int kMargin = 12;
      const render::SurfaceBuffer& s = truth->surface;
      const int x0 = std::max(0, s.roi_x0 - kMargin), y0 = std::max(0, s.roi_y0 - kMargin);
      const int x1 = std::min(s.width, s.roi_x1 + kMargin), y1 = std::min(s.height, s.roi_y1 + kMargin);
      pictures.crop = x1 > x0 && y1 > y0 ? cv::Rect(x0, y0, x1 - x0, y1 - y0) : cv::Rect(0, 0, s.width, s.height);
    }
    pictures.images.emplace_back("target", truth->target.clone());

    // Uncompensated: the appliance's own target (its model at the estimated pose)
    // sent through the measured pixel map, as a projector without the loop would.
    {
      auto stage = pipeline::CompensationStage::create(cone, measured->map, measured->mixing, shipped);
      if (!stage) return stage.status();
      FABMARK_TRY(loop.frame(**stage, *pose, truth->surface));
      const cv::Mat& target = (*stage)->target();
      auto projector = compensation::camera_to_projector(target, measured->map);
      if (!projector) return projector.status();
      FABMARK_TRY(loop.show(*projector, truth->surface));
      out.uncompensated.push_back(score(loop.capture(), *truth).error);
      pictures.images.emplace_back("uncompensated", loop.capture().clone());
      const Rgb& e = out.uncompensated.back();
      log(format_line("%-9s pose %.3f mm off (%d markers); uncompensated: error %.2f %.2f %.2f", name.c_str(),
                      tracked.marker_error_mm, tracked.markers, e[0], e[1], e[2]));
    }

    for (std::size_t v = 0; v < kCompensationVariantCount; ++v) {
      const CompensationVariant& variant = kCompensationVariants[v];
      auto stage =
          pipeline::CompensationStage::create(cone, measured->map, measured->mixing, variant_config(shipped, variant));
      if (!stage) return stage.status();
      CompensationCase c{appearance, v, {}, 0};
      for (int t = 0; t < n; ++t) {
        FABMARK_TRY(loop.frame(**stage, *pose, truth->surface));
        c.iterations.push_back(score(loop.capture(), *truth));
        if (v < kCompensationCases && (t == 0 || (v == 1 && t == n - 1)))
          pictures.images.emplace_back(std::string(variant.key) + ", iteration " + std::to_string(t + 1),
                                       loop.capture().clone());
      }
      c.clipped_pixels = loop.clipped();
      log(format_line("%-9s %-16s: iteration 1 %.2f, 2 %.2f, %d %.2f (clipped pixels at the end: %d)", name.c_str(),
                      variant.key, mean3(c.iterations[0].error), mean3(c.iterations[1].error), n,
                      mean3(c.iterations.back().error), c.clipped_pixels));
      out.cases.push_back(std::move(c));
    }
    out.pictures.push_back(std::move(pictures));

    // The move, with the method the appliance runs and each way of keeping A. The
    // cone turns and shifts over kMoveFrames IR frames (a fifth of a second at 60 Hz)
    // and the tracker follows it frame by frame, as on the rig; the stage then
    // projects with the last estimate.
    constexpr int kMoveFrames = 12;
    const double spin0 = options.move_start_rad;
    sim::VirtualRig moved(world, render::SceneObject(cone, layout, appearance));
    TrackedPose tracked_b{appearance, true};
    Result<pipeline::PoseSample> pose_b = Status::error(ErrorCode::not_found, "no frame");
    for (int k = 1; k <= kMoveFrames; ++k) {
      const double f = static_cast<double>(k) / kMoveFrames;
      moved.set_pose(cone_pose(world, options.distance_mm, spin0 + f * 6.0 * std::numbers::pi / 180.0, f * 4.0));
      pose_b = track(moved, tracker, layout, ++ir_seed, tracked_b);
    }
    if (!pose_b) return Status(pose_b.status()).prefix("%s, after the move: ", name.c_str());
    out.poses.push_back(tracked_b);
    auto truth_b = truth_at(moved, measured->map);
    if (!truth_b) return truth_b.status();
    CompensationMove mv{appearance, {}};
    using Memory = pipeline::CompensationStageConfig::ReflectanceMemory;
    const Memory ways[kMemoryWays] = {Memory::surface, Memory::camera_reset, Memory::model_atlas, Memory::camera_kept};
    for (std::size_t way = 0; way < kMemoryWays; ++way) {
      pipeline::CompensationStageConfig config = shipped;
      config.memory = ways[way];
      auto stage = pipeline::CompensationStage::create(cone, measured->map, measured->mixing, config);
      if (!stage) return stage.status();
      for (int t = 0; t < n; ++t) FABMARK_TRY(loop.frame(**stage, *pose, truth->surface));
      for (int t = 0; t < 5; ++t) {
        FABMARK_TRY(loop.frame(**stage, *pose_b, truth_b->surface));
        mv.after[way].push_back(mean3(score(loop.capture(), *truth_b).error));
      }
    }
    std::string after = format_line("%-9s proposed after a move (pose %.3f mm off), iterations 1..5:", name.c_str(),
                                    tracked_b.marker_error_mm);
    for (std::size_t way = 0; way < kMemoryWays; ++way) {
      after += way == 0 ? " " : " | ";
      after += kMemoryWayLabels[way];
      for (const double e : mv.after[way]) after += format_line(" %.2f", e);
    }
    log(after);
    out.moves.push_back(std::move(mv));
  }
  return out;
}

}  // namespace fabmark::eval
