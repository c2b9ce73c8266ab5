// SPDX-License-Identifier: MIT
// `fabmark bench loop`: the appliance's whole loop at full resolution (1280x960 IR
// pair, 1280x800 projector) with the simulator's rendering taken out of it: the
// IR pairs of one trajectory period are rendered first (timed separately), then
// replayed by paced cameras at the target rate into the real loop (registration
// stage, projection stage, paced projector). Reports the sustained rate, period
// jitter, capture-to-vblank latency and the loop's own work per frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/eval/virtual_appliance.hpp"
#include "app/markers/spread.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"
#include "hal/fake/fake_camera.hpp"
#include "hal/fake/fake_projector.hpp"
#include "hal/fake/fake_strobe.hpp"

namespace fabmark::cli {

int cmd_bench_loop(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "no-predict", "constant-velocity"});
  if (!args || !args->positional().empty()) {
    std::fprintf(stderr,
                 "usage: fabmark bench loop [--rate HZ] [--seconds N] [--frames-rendered N] [--json]\n"
                 "                          [--speed MM_PER_S [--no-predict | --constant-velocity]]\n"
                 "  --speed: the cone sways with its centre peaking at MM_PER_S, the replay set one whole period\n"
                 "  of it, and each shown frame is scored against where the cone is at its vblank\n");
    return 2;
  }
  auto speed = args->number("speed", 0, 0, 5000);
  if (!speed) {
    std::fprintf(stderr, "fabmark bench loop: %s\n", speed.status().c_str());
    return 2;
  }
  auto rate = args->number("rate", 120, 1, 1000);
  auto seconds = args->number("seconds", 5, 0.5, 600);
  auto rendered = args->integer("frames-rendered", 60, 2, 2000);
  if (!rate || !seconds || !rendered) {
    std::fprintf(stderr, "fabmark bench loop: %s\n",
                 (!rate      ? rate.status()
                  : !seconds ? seconds.status()
                             : rendered.status())
                     .c_str());
    return 2;
  }
  const rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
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

  const hal::CameraMode mode{rig.ir.left.width, rig.ir.left.height, hal::PixelFormat::grey, 1.0 / *rate};
  hal::FakeCamera left(mode, std::move(left_frames), 4, true), right(mode, std::move(right_frames), 4, false);
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({rig.projector.width, rig.projector.height, *rate}, 2, true);
  pipeline::RegistrationStage tracker(rig.ir, *layout);
  pipeline::CrosshairStage projection(rig.projector, rig.rgb_from_left, *layout);
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = *rate;
  config.predict = !args->has("no-predict");
  config.prediction.centre_model = pipeline::layout_centroid(*layout);
  if (args->has("constant-velocity")) config.prediction.acceleration = false;
  hal::Rig hal_rig{&left, &right, nullptr, &strobe, &projector};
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
  eval::PhotonProbe probe(tracker, projection, shown_at, *layout,
                          eval::ProjectionGeometry{rig.projector, rig.rgb_from_left, rig.projector, rig.rgb_from_left,
                                                   rig.rgb, rig.rgb_from_left},
                          static_cast<std::size_t>(*seconds * *rate) + 16);
  pipeline::Appliance app(hal_rig, probe, probe, config);
  projector.set_epoch(epoch);
  left.set_epoch(epoch - 1'000'000);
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
  if (args->has("json")) {
    std::printf(
        "{\"speed_mm_s\": %.1f, \"prediction\": %s, \"misregistration_mm\": {\"exposure\": %s, "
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
  std::printf("fabmark bench loop: %.0f Hz target, %.1f s, 1280x960 IR pair -> 1280x800 projector\n", *rate, elapsed);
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
