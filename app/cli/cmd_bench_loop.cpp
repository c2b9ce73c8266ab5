// SPDX-License-Identifier: MIT
// `fabmark bench loop`: the appliance's whole loop at full resolution (1280x960 IR
// pair, 1280x800 projector) with the simulator's rendering taken out of it: the
// IR pairs of one trajectory period (and the RGB frames of the closed loop) are
// rendered first (timed separately), then replayed by paced cameras at the target
// rate into the real loop (registration stage, the compensation stage as the
// appliance runs it, or with --crosshair the tracking-only cross-hairs, paced
// projector). Reports the sustained rate, period jitter, capture-to-vblank latency,
// the loop's own work per frame and each stage's share of it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/rig_option.hpp"
#include "app/eval/virtual_appliance.hpp"
#include "app/markers/spread.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/compensation_inputs.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"
#include "hal/fake/fake_camera.hpp"
#include "hal/fake/fake_projector.hpp"
#include "hal/fake/fake_strobe.hpp"

namespace fabmark::cli {

int cmd_bench_loop(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "no-predict", "constant-velocity", "crosshair"});
  if (!args) std::fprintf(stderr, "fabmark bench loop: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) {
    std::fprintf(
        stderr,
        "usage: fabmark bench loop [--rate HZ] [--seconds N] [--frames-rendered N] [--json] [--crosshair]\n"
        "                          [--rig RIG.yaml] [--rgb-rate HZ]\n"
        "                          [--speed MM_PER_S [--no-predict | --constant-velocity]]\n"
        "  the loop as the appliance runs it: track, render the model and the target, compensate (with\n"
        "  the RGB camera replayed at --rgb-rate, default 30 Hz), present; the pixel map and V, E come\n"
        "  from the rig file's calibration (--rig; default the virtual rig as `fabmark calibrate rig`\n"
        "  measured it). --crosshair: tracking and cross-hairs only, on the perfectly calibrated rig.\n"
        "  --speed: the cone sways with its centre peaking at MM_PER_S, the replay set one whole period\n"
        "  of it, and each shown frame is scored against where the cone is in the middle of the period it is lit\n");
    return 2;
  }
  const bool crosshair = args->has("crosshair");
  auto speed = args->number("speed", 0, 0, 5000);
  if (!speed) {
    std::fprintf(stderr, "fabmark bench loop: %s\n", speed.status().c_str());
    return 2;
  }
  auto rate = args->number("rate", 120, 1, 1000);
  auto seconds = args->number("seconds", 5, 0.5, 600);
  auto rendered = args->integer("frames-rendered", 60, 2, 2000);
  auto rgb_rate = args->number("rgb-rate", 30, 1, 240);
  for (const Status& s : {rate.status(), seconds.status(), rendered.status(), rgb_rate.status()}) {
    if (!s) {
      std::fprintf(stderr, "fabmark bench loop: %s\n", s.c_str());
      return 2;
    }
  }
  // The compensation needs what calibration on the rig measured (the pixel map, V
  // and E); the tracking-only loop runs on the world's own cameras.
  std::optional<ApplianceRig> calibrated;
  if (!crosshair) {
    auto chosen = appliance_rig_option(*args, true);
    if (!chosen) {
      std::fprintf(stderr, "fabmark bench loop: %s\n", chosen.status().c_str());
      return 1;
    }
    calibrated = std::move(*chosen);
  }
  const rig::VirtualWorld rig = calibrated ? rig::virtual_world(calibrated->file) : rig::VirtualWorld::paper_default();
  auto scene = sim::default_scene(rig);
  auto layout = markers::spread_markers(scene->mesh, "cone", markers::SpreadConfig{});
  if (!scene || !layout) {
    std::fprintf(stderr, "fabmark bench loop: %s\n", (!scene ? scene.status() : layout.status()).c_str());
    return 1;
  }
  scene->trajectory.amplitude_mm = Eigen::Vector3d(30, 15, 25);
  scene->trajectory.spin_rad_per_s = 0.25;
  scene->trajectory.wobble_rad = 0.12;
  long long replay = *rendered;
  if (*speed > 0) {
    // A whole number of frames per period, so the replay loops without a jump and
    // the truth at any instant is the trajectory at that instant. No spin (it would
    // not repeat with the period).
    scene->trajectory.sway_at(*speed);
    replay = std::max(2LL, std::llround(scene->trajectory.period_s * *rate));
    scene->trajectory.period_s = static_cast<double>(replay) / *rate;
    scene->trajectory.spin_rad_per_s = 0;
  }
  sim::VirtualRig world(rig, render::SceneObject(scene->mesh, *layout, markers::Appearance::naive));
  // Render the replay set: consecutive frames at the target rate.
  std::vector<std::vector<std::byte>> left_frames, right_frames;
  cv::Mat l, r;
  const MonoNs r0 = monotonic_now_ns();
  for (long long k = 0; k < replay; ++k) {
    world.set_exposure(scene->trajectory, static_cast<double>(k) / *rate);
    world.render_ir_pair(true, static_cast<std::uint64_t>(k), l, r);
    left_frames.emplace_back(reinterpret_cast<const std::byte*>(l.data),
                             reinterpret_cast<const std::byte*>(l.data) + l.total());
    right_frames.emplace_back(reinterpret_cast<const std::byte*>(r.data),
                              reinterpret_cast<const std::byte*>(r.data) + r.total());
    std::fprintf(stderr, "\rrendering the replay set: %lld/%lld IR pairs", k + 1, replay);
  }
  const double render_ms = ns_to_ms(monotonic_now_ns() - r0) / static_cast<double>(replay);
  std::fprintf(stderr, "\n");

  // The closed loop's RGB camera, replayed: what it would see of the cone under a
  // mid-grey projection at its own rate over the same period. The content does not
  // change the stage's work per frame (every surface pixel is computed), only its
  // timing matters here; `fabmark eval compensation` measures what it converges to.
  std::vector<std::vector<std::byte>> rgb_frames;
  if (!crosshair) {
    auto camera = sim::RgbCapture::create(rig, 7);
    if (!camera) {
      std::fprintf(stderr, "fabmark bench loop: %s\n", camera.status().c_str());
      return 1;
    }
    const long long count = std::max(2LL, std::llround(static_cast<double>(replay) * *rgb_rate / *rate));
    const cv::Mat grey(rig.projector.height, rig.projector.width, CV_8UC3, cv::Scalar::all(128));
    cv::Mat image(rig.rgb.height, rig.rgb.width, CV_8UC3);
    for (long long k = 0; k < count; ++k) {
      world.set_exposure(scene->trajectory, static_cast<double>(k) / *rgb_rate);
      sim::RgbCaptureStats stats;
      if (Status s = camera->capture(world.surface(sim::CameraId::rgb), Eigen::Vector3f(0.95f, 0.93f, 0.90f), grey,
                                     image, stats);
          !s) {
        std::fprintf(stderr, "fabmark bench loop: %s\n", s.c_str());
        return 1;
      }
      rgb_frames.emplace_back(reinterpret_cast<const std::byte*>(image.data),
                              reinterpret_cast<const std::byte*>(image.data) + image.total() * image.elemSize());
      std::fprintf(stderr, "\rrendering the RGB replay: %lld/%lld frames", k + 1, count);
    }
    std::fprintf(stderr, "\n");
  }

  const hal::CameraMode mode{rig.ir.left.width, rig.ir.left.height, hal::PixelFormat::grey, 1.0 / *rate};
  hal::FakeCamera left(mode, std::move(left_frames), 4, true), right(mode, std::move(right_frames), 4, false);
  std::unique_ptr<hal::FakeCamera> rgb_camera;
  if (!crosshair)
    rgb_camera = std::make_unique<hal::FakeCamera>(
        hal::CameraMode{rig.rgb.width, rig.rgb.height, hal::PixelFormat::rgb24, 1.0 / *rgb_rate}, std::move(rgb_frames),
        4, true);
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({rig.projector.width, rig.projector.height, *rate}, 2, true);
  // The estimation side: the rig file's calibration for the appliance's loop, the
  // world's cameras for the tracking-only one (its misregistration is the predictor's).
  std::optional<rig::ApplianceCalibration> cal;
  if (calibrated) {
    auto c = rig::appliance_calibration(calibrated->file, calibrated->name);
    if (!c) {
      std::fprintf(stderr, "fabmark bench loop: %s\n", c.status().c_str());
      return 1;
    }
    cal = *c;
  }
  pipeline::RegistrationStage tracker(cal ? cal->ir : rig.ir, *layout);
  pipeline::CrosshairStage crosshairs(rig.projector, rig.rgb_from_left, *layout);
  std::unique_ptr<pipeline::MeasuredProjection> measured;
  std::unique_ptr<pipeline::CompensationStage> compensation;
  if (cal) {
    auto m = pipeline::read_measured_projection(calibrated->file, calibrated->name, *cal);
    if (!m) {
      std::fprintf(stderr, "fabmark bench loop: %s\n", m.status().c_str());
      return 1;
    }
    measured = std::make_unique<pipeline::MeasuredProjection>(std::move(*m));
    pipeline::CompensationStageConfig cc =
        pipeline::compensation_stage_config(*cal, *layout, markers::Appearance::naive);
    cc.rgb_exposure_ns = 1'000'000;  // the replayed frames carry no exposure length
    auto stage = pipeline::CompensationStage::create(scene->mesh, measured->map, measured->mixing, cc);
    if (!stage) {
      std::fprintf(stderr, "fabmark bench loop: %s\n", stage.status().c_str());
      return 1;
    }
    compensation = std::move(*stage);
  }
  pipeline::ProjectionStage& projection =
      compensation ? static_cast<pipeline::ProjectionStage&>(*compensation) : crosshairs;
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = *rate;
  config.predict = !args->has("no-predict");
  config.prediction.centre_model = layout->centroid();
  if (args->has("constant-velocity")) config.prediction.acceleration = false;
  hal::Rig hal_rig{&left, &right, rgb_camera.get(), &strobe, &projector};
  // Cameras triggered from the display: each pair is read out 1 ms before a vblank,
  // so the loop finds it when it wakes and can show it at the next vblank.
  const MonoNs epoch = monotonic_now_ns() + 50'000'000;
  // The frame read out at epoch + k periods was exposed from one period before and
  // shows replay frame k: the trajectory at k / rate, less the exposures the
  // camera skipped when the reader fell behind (their images come later).
  const auto period_ns = static_cast<MonoNs>(1e9 / *rate);
  const MonoNs exposure0 = epoch - 1'000'000 - period_ns;
  const sim::Trajectory trajectory = scene->trajectory;
  const double cycle_s = static_cast<double>(replay) / *rate;
  const auto shown_at = [&, period_s = 1.0 / *rate](MonoNs t) {
    const double s = static_cast<double>(t - exposure0) * 1e-9 - static_cast<double>(left.frames_skipped()) * period_s;
    return trajectory.at(std::fmod(s + cycle_s * 1e6, cycle_s));
  };
  eval::PhotonProbe probe(
      tracker, projection, shown_at, *layout,
      eval::ProjectionGeometry{cal ? cal->projector : rig.projector, cal ? cal->projector_from_left : rig.rgb_from_left,
                               rig.projector, rig.rgb_from_left, rig.rgb, rig.rgb_from_left},
      static_cast<std::size_t>(*seconds * *rate) + 16);
  pipeline::Appliance app(hal_rig, probe, probe, config);
  projector.set_epoch(epoch);
  left.set_epoch(epoch - 1'000'000);
  if (rgb_camera) rgb_camera->set_epoch(epoch + period_ns / 3);
  std::atomic<bool> stop{false};
  const auto frames = static_cast<std::uint64_t>(*seconds * *rate);
  const MonoNs t0 = monotonic_now_ns();
  if (Status s = app.run(stop, frames); !s) {
    std::fprintf(stderr, "fabmark bench loop: %s\n", s.c_str());
    return 1;
  }
  const double elapsed = ns_to_ms(monotonic_now_ns() - t0) / 1000;
  const auto& st = app.stats();
  const double fps = static_cast<double>(st.frames_presented) / elapsed;
  const double pairs = static_cast<double>(st.tracked) / elapsed;
  const double period_ms = 1000 / *rate;
  // Misregistration when shown: only with --speed is the truth at every instant known.
  const double photon = *speed > 0 ? eval::mean_scored(probe.photon_mm()) : -1;
  const double predicted = *speed > 0 ? eval::mean_scored(probe.photon_predicted_mm()) : -1;
  const double at_exposure = *speed > 0 ? eval::mean_scored(probe.exposure_mm()) : -1;
  const auto mm = [](double v) {
    char b[32];
    if (v < 0) return std::string("null");
    std::snprintf(b, sizeof b, "%.4f", v);
    return std::string(b);
  };
  // Each stage's time per frame. With the cross-hairs the projection stage is one
  // drawing (render) and there is nothing to compensate.
  struct Share {
    const DurationHistogram* h = nullptr;
    [[nodiscard]] double p(double q) const { return h != nullptr ? h->percentile_ms(q) : 0; }
  };
  const Share track{&st.track_ms};
  const Share render{compensation ? &compensation->times().render_ms : &st.project_ms};
  const Share compensate{compensation ? &compensation->times().compensate_ms : nullptr};
  const Share output{compensation ? &compensation->times().output_ms : nullptr};
  const Share flip{&st.present_ms}, cycle{&st.cycle_ms};
  const Share learn{compensation ? &compensation->times().learn_ms : nullptr};
  const auto stage_json = [](const char* name, const Share& x) {
    char b[96];
    if (x.h == nullptr) {
      std::snprintf(b, sizeof b, "\"%s\": null", name);
    } else {
      std::snprintf(b, sizeof b, "\"%s\": {\"p50\": %.3f, \"p99\": %.3f}", name, x.p(0.5), x.p(0.99));
    }
    return std::string(b);
  };
  if (args->has("json")) {
    std::printf("{\"stage\": \"%s\", \"rgb_rate_hz\": %s, \"stage_ms\": {%s, %s, %s, %s, %s, %s}, %s, ",
                compensation ? "compensation" : "crosshair", compensation ? mm(*rgb_rate).c_str() : "null",
                stage_json("track", track).c_str(), stage_json("render", render).c_str(),
                stage_json("compensate", compensate).c_str(), stage_json("present", output).c_str(),
                stage_json("flip", flip).c_str(), stage_json("learn_per_rgb_frame", learn).c_str(),
                stage_json("cycle_ms", cycle).c_str());
    std::printf(
        "\"speed_mm_s\": %.1f, \"prediction\": %s, \"misregistration_mm\": {\"exposure\": %s, "
        "\"photon\": %s, \"photon_predicted\": %s}, ",
        *speed, config.predict ? "true" : "false", mm(at_exposure).c_str(), mm(photon).c_str(), mm(predicted).c_str());
    std::printf(
        "\"rate_hz\": %.1f, \"fps\": %.2f, \"tracked_pairs_per_s\": %.2f, \"period_jitter_ms\": {\"p50\": %.3f, "
        "\"p99\": %.3f, \"max\": %.3f}, \"latency_ms\": {\"p50\": %.3f, \"p99\": %.3f}, \"frame_work_ms\": "
        "{\"p50\": %.3f, \"p99\": %.3f}, \"track_ms\": {\"p50\": %.3f, \"p99\": %.3f}, \"deadline_misses\": "
        "%llu, \"simulator_ms_per_pair\": %.2f}\n",
        *rate, fps, pairs, st.period_jitter_ms.percentile_ms(0.5), st.period_jitter_ms.percentile_ms(0.99),
        st.period_jitter_ms.max_ms(), st.latency_ms.percentile_ms(0.5), st.latency_ms.percentile_ms(0.99),
        st.work_ms.percentile_ms(0.5), st.work_ms.percentile_ms(0.99), st.track_ms.percentile_ms(0.5),
        st.track_ms.percentile_ms(0.99), static_cast<unsigned long long>(st.deadline_misses), render_ms);
    return 0;
  }
  std::printf("fabmark bench loop: %.0f Hz target, %.1f s, 1280x960 IR pair -> 1280x800 projector, %s\n", *rate,
              elapsed, compensation ? "compensation (the appliance's loop)" : "cross-hairs (tracking only)");
  std::printf("  sustained            %.1f fps presented (%.2f of target), %.1f tracked pairs/s\n", fps, fps / *rate,
              pairs);
  std::printf("  period jitter        p50 %.3f ms, p99 %.3f ms, max %.3f ms (target p99 < 1 ms)\n",
              st.period_jitter_ms.percentile_ms(0.5), st.period_jitter_ms.percentile_ms(0.99),
              st.period_jitter_ms.max_ms());
  std::printf("  capture -> vblank    p50 %.2f ms, p99 %.2f ms = %.2f periods (target < 2 periods)\n",
              st.latency_ms.percentile_ms(0.5), st.latency_ms.percentile_ms(0.99),
              st.latency_ms.percentile_ms(0.99) / period_ms);
  std::printf("  loop work per frame  p50 %.3f ms, p99 %.3f ms (track p50 %.3f, p99 %.3f)\n",
              st.work_ms.percentile_ms(0.5), st.work_ms.percentile_ms(0.99), st.track_ms.percentile_ms(0.5),
              st.track_ms.percentile_ms(0.99));
  std::printf(
      "  per stage, p50 / p99 track %.3f / %.3f ms, render %.3f / %.3f, compensate %.3f / %.3f, present "
      "%.3f / %.3f, flip %.3f / %.3f\n",
      track.p(0.5), track.p(0.99), render.p(0.5), render.p(0.99), compensate.p(0.5), compensate.p(0.99), output.p(0.5),
      output.p(0.99), flip.p(0.5), flip.p(0.99));
  if (compensation)
    std::printf("  learning (in compensate) p50 %.3f ms, p99 %.3f ms per RGB frame at %.0f Hz\n", learn.p(0.5),
                learn.p(0.99), *rgb_rate);
  std::printf(
      "  whole frame          p50 %.3f ms, p99 %.3f ms on the processing core (with the RGB frames' learning)\n",
      cycle.p(0.5), cycle.p(0.99));
  std::printf("  deadline misses      %llu of %llu frames; camera frames missed %llu\n",
              static_cast<unsigned long long>(st.deadline_misses), static_cast<unsigned long long>(st.frames_presented),
              static_cast<unsigned long long>(st.frames_missed));
  std::printf("  simulator (separate) %.2f ms per IR pair rendered\n", render_ms);
  if (photon >= 0)
    std::printf(
        "  misregistration      %.3f mm at exposure, %.3f mm when shown, %.3f mm shown with prediction (%s), "
        "at %.0f mm/s\n",
        at_exposure, photon, predicted, config.predict ? "projected" : "not projected", *speed);
  std::printf("  real-time            %s\n", st.realtime_note[0] ? st.realtime_note : "SCHED_FIFO, memory locked");
  return 0;
}

}  // namespace fabmark::cli
