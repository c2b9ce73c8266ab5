// SPDX-License-Identifier: MIT
// `fabmark bench loop`: the appliance's whole loop at full resolution (1280x960 IR
// pair, 1280x800 projector) with the simulator's rendering taken out of it: the
// IR pairs of one trajectory period are rendered first (timed separately), then
// replayed by paced cameras at the target rate into the real loop (registration
// stage, projection stage, paced projector). Reports the sustained rate, period
// jitter, capture-to-vblank latency and the loop's own work per frame.
#include <cstdio>
#include <cstring>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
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
  auto args = Args::parse(argc, argv, 0, {"json"});
  if (!args || !args->positional().empty()) {
    std::fprintf(stderr, "usage: fabmark bench loop [--rate HZ] [--seconds N] [--frames-rendered N] [--json]\n");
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
  sim::VirtualRig world(rig, render::SceneObject(scene->mesh, *layout, markers::Appearance::naive));
  // Render the replay set: consecutive frames at the target rate.
  std::vector<std::vector<std::byte>> left_frames, right_frames;
  cv::Mat l, r;
  const MonoNs r0 = monotonic_now_ns();
  for (long long k = 0; k < *rendered; ++k) {
    world.set_pose(scene->trajectory.at(static_cast<double>(k) / *rate));
    world.render_ir_pair(true, static_cast<std::uint64_t>(k), l, r);
    left_frames.emplace_back(reinterpret_cast<const std::byte*>(l.data),
                             reinterpret_cast<const std::byte*>(l.data) + l.total());
    right_frames.emplace_back(reinterpret_cast<const std::byte*>(r.data),
                              reinterpret_cast<const std::byte*>(r.data) + r.total());
    std::fprintf(stderr, "\rrendering the replay set: %lld/%lld IR pairs", k + 1, *rendered);
  }
  const double render_ms = ns_to_ms(monotonic_now_ns() - r0) / static_cast<double>(*rendered);
  std::fprintf(stderr, "\n");

  const hal::CameraMode mode{rig.ir.left.width, rig.ir.left.height, hal::PixelFormat::grey, 1.0 / *rate};
  hal::FakeCamera left(mode, std::move(left_frames), 4, true), right(mode, std::move(right_frames), 4, false);
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({rig.projector.width, rig.projector.height, *rate}, 2, true);
  pipeline::RegistrationStage tracker(rig.ir, *layout);
  pipeline::CrosshairStage projection(rig.projector, rig.rgb_from_left, *layout);
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = *rate;
  hal::Rig hal_rig{&left, &right, nullptr, &strobe, &projector};
  pipeline::Appliance app(hal_rig, tracker, projection, config);
  // Cameras triggered from the display: each pair is read out 1 ms before a vblank,
  // so the loop finds it when it wakes and can show it at the next vblank.
  const MonoNs epoch = monotonic_now_ns() + 50'000'000;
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
  if (args->has("json")) {
    std::printf(
        "{\"rate_hz\": %.1f, \"fps\": %.2f, \"tracked_pairs_per_s\": %.2f, \"period_jitter_ms\": {\"p50\": %.3f, "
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
  std::printf("  real-time            %s\n", st.realtime_note[0] ? st.realtime_note : "SCHED_FIFO, memory locked");
  return 0;
}

}  // namespace fabmark::cli
