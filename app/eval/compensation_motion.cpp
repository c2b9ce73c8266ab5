// SPDX-License-Identifier: MIT
#include "app/eval/compensation_motion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "app/eval/compensation_scene.hpp"
#include "app/geometry/primitives.hpp"
#include "app/pipeline/compensation_inputs.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/pipeline/pose_predictor.hpp"
#include "app/registration/registration.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/rgb_capture.hpp"

namespace fabmark::eval {
namespace {

using Memory = pipeline::CompensationStageConfig::ReflectanceMemory;
constexpr Memory kWays[kMemoryWays] = {Memory::surface, Memory::camera_reset, Memory::model_atlas, Memory::camera_kept};
constexpr MonoNs kOrigin = 1'000'000'000;  // virtual time of the first vblank
constexpr MonoNs kPeriod = 16'666'667;     // the projector at 60 Hz
constexpr std::size_t kHistory = 8;        // projector frames kept for the camera

MonoNs ns(double s) { return static_cast<MonoNs>(std::llround(s * 1e9)); }

// The projector's frames as shown: frame k from vblank k until vblank k + 1.
struct ShownFrames {
  std::array<cv::Mat, kHistory> rgb;
  std::array<MonoNs, kHistory> shown_ns{};
  std::size_t count = 0;
  // The frame on screen at t (black before the first), and the next vblank after it.
  const cv::Mat* at(MonoNs t, const cv::Mat& black, MonoNs& next) const {
    for (std::size_t back = 0; back < std::min(count, kHistory); ++back) {
      const std::size_t i = (count - 1 - back) % kHistory;
      if (shown_ns[i] <= t) {
        next = back == 0 ? shown_ns[i] + kPeriod : shown_ns[(count - back) % kHistory];
        return &rgb[i];
      }
    }
    next = count > 0 ? shown_ns[(count - std::min(count, kHistory)) % kHistory] : kOrigin;
    return count < kHistory ? &black : nullptr;
  }
};

}  // namespace

Result<std::vector<MotionResult>> evaluate_motion(const rig::RigFile& rig, const std::string& rig_name,
                                                  const std::vector<double>& speeds_mm_s,
                                                  const std::vector<std::size_t>& ways,
                                                  const MotionEvalOptions& options) {
  if (!(options.seconds > options.settle_s) || !(options.settle_s >= 0) || !(options.radius_mm > 0) ||
      !(options.camera_interval_s > 0) || !(options.camera_exposure_s > 0) ||
      !(options.camera_exposure_s <= options.camera_interval_s))
    return Status::error(ErrorCode::invalid_argument,
                         "motion eval: %g s with %g s to settle, a %g mm circle, camera every %g s exposing %g s",
                         options.seconds, options.settle_s, options.radius_mm, options.camera_interval_s,
                         options.camera_exposure_s);
  for (const std::size_t w : ways)
    if (w >= kMemoryWays) return Status::error(ErrorCode::invalid_argument, "motion eval: no memory way %zu", w);
  const rig::VirtualWorld world = rig::virtual_world(rig);
  auto cal = rig::appliance_calibration(rig, rig_name);
  if (!cal) return cal.status();
  auto measured = pipeline::read_measured_projection(rig, rig_name, *cal);
  if (!measured) return measured.status();
  const auto cone = geometry::make_cone();
  const auto layout = sim::cone_test_layout(cone);
  const pipeline::CompensationStageConfig shipped =
      pipeline::compensation_stage_config(*cal, layout, markers::Appearance::naive);
  const int pw = world.projector.width, ph = world.projector.height;
  const MonoNs exposure = ns(options.camera_exposure_s), latency = ns(options.camera_latency_s);
  const auto frames = static_cast<int>(std::ceil(options.seconds / 1e-9 / static_cast<double>(kPeriod)));

  std::vector<MotionResult> results;
  for (const double speed : speeds_mm_s) {
    MotionResult result;
    result.speed_mm_s = speed;
    // A circle at constant speed across the RGB camera's view (a hand moving the
    // object round), starting at its centre's right.
    const double omega = speed / options.radius_mm;
    const auto true_pose = [&](MonoNs t) {
      const double s = static_cast<double>(t - kOrigin) * 1e-9;
      return cone_pose(world, options.distance_mm, 0, options.radius_mm * (std::cos(omega * s) - 1),
                       options.radius_mm * std::sin(omega * s));
    };
    for (const std::size_t way : ways) {
      sim::VirtualRig scene(world, render::SceneObject(cone, layout, markers::Appearance::naive));
      registration::Registration tracker(cal->ir, layout, {});
      pipeline::PosePredictorConfig prediction;
      prediction.centre_model = layout.centroid();
      pipeline::PosePredictor predictor(prediction);
      pipeline::CompensationStageConfig config = shipped;
      config.memory = kWays[way];
      auto stage = pipeline::CompensationStage::create(cone, measured->map, measured->mixing, config);
      if (!stage) return stage.status();
      auto camera = sim::RgbCapture::create(world, options.seed + 7);
      if (!camera) return camera.status();
      std::vector<std::byte> xrgb(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph) * 4);
      const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
      ShownFrames shown;
      for (cv::Mat& m : shown.rgb) m.create(ph, pw, CV_8UC3);
      const cv::Mat black = cv::Mat::zeros(ph, pw, CV_8UC3);
      cv::Mat capture(world.rgb.height, world.rgb.width, CV_8UC3);
      pipeline::PoseSample held;
      double error_sum = 0, pose_sum = 0, blurred_sum = 0;
      cv::Mat blurred_f, blurred;
      int scored = 0, posed = 0, tracked = 0;
      std::uint64_t next_exposure = 0;
      cv::Mat left, right;
      for (int k = 0; k < frames; ++k) {
        const MonoNs vblank = kOrigin + static_cast<MonoNs>(k) * kPeriod;
        // The IR pair of one period before, blurred by the motion over the strobe's
        // exposure (rig().ir_exposure_ms about that instant) as the IR cameras see it.
        const MonoNs ir_at = vblank - kPeriod;
        scene.set_exposure([&](double t) { return true_pose(kOrigin + static_cast<MonoNs>(std::llround(t * 1e9))); },
                           static_cast<double>(ir_at - kOrigin) * 1e-9);
        scene.render_ir_pair(true, options.seed * 100000 + static_cast<std::uint64_t>(k), left, right);
        const registration::PoseEstimate& e = tracker.process(left, right, ir_at);
        pipeline::PoseSample pose = held;
        if (e.status == registration::PoseStatus::ok) {
          pose.state = pipeline::TrackState::tracking;
          pose.set_pose(e.pose);
          pose.exposure_ns = ir_at;
          pose.markers = static_cast<int>(tracker.markers_used().size());
          predictor.update(pose);
          ++tracked;
          held = pose;
          held.state = pipeline::TrackState::held;
        }
        // Drawn for the middle of the period it is lit for, as the appliance draws it
        // (pipeline/stages.hpp, PoseSample::display_ns), and scored there.
        pose.display_ns = vblank + kPeriod / 2;
        if (pose.state != pipeline::TrackState::lost) pose = predictor.predict(pose, pose.display_ns);
        (*stage)->project(pose, pose.state == pipeline::TrackState::lost, back);
        (*stage)->presented(vblank);
        if (pose.state != pipeline::TrackState::lost) {
          const geometry::RigidTransform truth = true_pose(pose.display_ns), drawn = pose.pose();
          double sum = 0;
          for (const auto& m : layout.markers) sum += (drawn.apply(m.centre) - truth.apply(m.centre)).norm();
          pose_sum += sum / static_cast<double>(layout.markers.size());
          ++posed;
        }
        cv::Mat& frame = shown.rgb[shown.count % kHistory];
        for (std::size_t i = 0; i < frame.total(); ++i) {  // XRGB8888 (B, G, R, X) -> RGB
          const auto* x = reinterpret_cast<const std::uint8_t*>(xrgb.data()) + 4 * i;
          frame.data[3 * i] = x[2], frame.data[3 * i + 1] = x[1], frame.data[3 * i + 2] = x[0];
        }
        shown.shown_ns[shown.count % kHistory] = vblank;
        ++shown.count;
        // Every RGB frame whose readout ended by this vblank reaches the stage now.
        while (true) {
          const MonoNs t0 = kOrigin + ns(options.camera_phase_s) +
                            static_cast<MonoNs>(static_cast<double>(next_exposure) * options.camera_interval_s * 1e9);
          if (t0 + exposure + latency > vblank) break;
          ++next_exposure;
          MonoNs flip = 0, after = 0;
          const cv::Mat* first = shown.at(t0, black, flip);
          if (first == nullptr) continue;  // older than the projector's history
          const cv::Mat* second = nullptr;
          float first_share = 1.f;
          if (flip < t0 + exposure) {  // a flip during the exposure: both frames' light, by their shares
            second = shown.at(t0 + exposure - 1, black, after);
            if (second == nullptr) continue;
            first_share = static_cast<float>(static_cast<double>(flip - t0) / static_cast<double>(exposure));
          }
          scene.set_pose(true_pose(t0 + exposure / 2));
          auto truth = truth_at(scene, measured->map);
          if (!truth) return truth.status();
          // The capture carries the object's motion over its exposure, as a camera's does.
          sim::MotionBlur* motion = scene.rgb_motion(true_pose(t0), true_pose(t0 + exposure));
          sim::RgbCaptureStats stats;
          FABMARK_TRY(camera->capture(truth->surface, kBaseColour, *first, second != nullptr ? *second : cv::Mat(),
                                      first_share, capture, stats, motion));
          hal::FrameView view;
          view.pixels =
              std::span<const std::byte>(reinterpret_cast<const std::byte*>(capture.data), capture.total() * 3);
          view.width = capture.cols;
          view.height = capture.rows;
          view.stride = 3 * capture.cols;
          view.format = hal::PixelFormat::rgb24;
          view.exposure_start_ns = t0;
          view.exposure_ns = exposure;
          view.sequence = static_cast<std::uint32_t>(next_exposure);
          view.slot = 0;
          (*stage)->observe(view);
          if (static_cast<double>(t0 - kOrigin) * 1e-9 < options.settle_s) continue;
          double e = 0;
          for (int c = 0; c < 3; ++c) e += mean_abs(capture, truth->target, truth->object, c) / 3;
          error_sum += e;
          // The target as this camera sees the object move over its exposure: the
          // blur is the camera's, not the projection's (a perfect projection is
          // captured exactly so).
          truth->target.convertTo(blurred_f, CV_32FC3);
          if (motion != nullptr && motion->extent_px() > 0.f)
            motion->apply(blurred_f, motion->reach(cv::boundingRect(truth->object), blurred_f.cols, blurred_f.rows));
          blurred_f.convertTo(blurred, CV_8UC3);
          double eb = 0;
          for (int c = 0; c < 3; ++c) eb += mean_abs(capture, blurred, truth->object, c) / 3;
          blurred_sum += eb;
          ++scored;
        }
      }
      result.error[way] = scored > 0 ? error_sum / scored : -1;
      result.error_blurred_target[way] = scored > 0 ? blurred_sum / scored : -1;
      result.captures = scored;
      result.pose_error_mm = posed > 0 ? pose_sum / posed : -1;
      result.tracked_fraction = static_cast<double>(tracked) / frames;
      if (options.log)
        options.log(
            format_line("moving at %5.0f mm/s, A %-22s: error %.2f (%.2f against the blurred target) over %d "
                        "captures (projected pose %.2f mm off, %.0f %% of IR pairs tracked)",
                        speed, kMemoryWayLabels[way], result.error[way], result.error_blurred_target[way], scored,
                        result.pose_error_mm, 100 * result.tracked_fraction));
    }
    results.push_back(result);
  }
  return results;
}

}  // namespace fabmark::eval
