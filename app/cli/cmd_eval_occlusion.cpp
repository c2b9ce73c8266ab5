// SPDX-License-Identifier: MIT
// `fabmark eval occlusion`: tracking with a hand in the way (the paper's section 5
// names occlusion as a limit it has).
//
// Protocol. The scene's object (the cone with its 17-marker test layout by
// default) stands still at each of --poses orientations (the default pose turned
// about the cone's axis); a capsule of --radius-mm (a forearm: 20 mm) held upright
// --gap-mm in front of the object (between it and the rig) is swept across the
// object's width in --positions steps, one IR pair at each. The tracker sees the
// pairs in order, as the appliance would while the hand crosses: it acquires the
// object on a pair without the hand, then tracks (its fast path from the last
// pose, falling back to a search). A second tracker registers each pair from
// scratch, with no memory. The truth scores only: the occluded fraction is the
// share of the markers facing both cameras (markers_facing_both) that the hand
// hides; a pose is wrong by eval::judge_pose; the misregistration is where a
// projection with the pose would land on the markers (eval::misregistration).
//
// Then the projection (--compensation-seconds S, 0 to skip): the appliance on the
// virtual rig, assembled from the rig file as `fabmark run` does, compensating,
// with the hand sweeping to and fro across the cone (period 4 s), run without
// and with the occlusion mask (CompensatorOptions::occlusion_spread). Each
// projector frame is scored against the truth: the projector pixels whose rays
// meet the hand at the frame's vblank, how many of them are lit (above 8 of 255)
// and the share of all the frame's light that falls on the hand.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/rig_option.hpp"
#include "app/eval/pose_verdict.hpp"
#include "app/eval/virtual_appliance.hpp"
#include "app/registration/registration.hpp"
#include "app/rig/rig_file.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::cli {
namespace {

// The occlusion mask's spread the projection runs with (CompensatorOptions::occlusion_spread):
// skin against the white print spreads by (0.55 + 0.02) / (0.95 + 0.02) over
// (0.30 + 0.02) / (0.90 + 0.02) = 1.69. Measured with one pose, 3 positions and
// 6 s: at 1.5 a 20 mm hand has 39 % fewer pixels lit, and a 3 mm finger (nearly
// nothing to mask) raises the compensation error from 32.6 to 36.6 (pixels of the
// object masked by mistake); at 1.6 (floor 0.05) the error does not rise but the
// hand keeps 85 % of its lit pixels.
constexpr float kMaskSpread = 1.5f;

// Occluded fraction buckets: none hidden, then quarters.
constexpr int kBuckets = 5;
const char* const kBucketNames[kBuckets] = {"0", "1-25", "26-50", "51-75", "76-100"};

int bucket_of(double fraction) {
  if (fraction <= 0) return 0;
  return std::clamp(static_cast<int>(std::ceil(fraction * 4 - 1e-9)), 1, kBuckets - 1);
}

struct Tally {
  int frames = 0;
  double markers_left = 0;  // facing both cameras with the hand there, summed
  int tracked = 0, tracked_wrong = 0;
  int scratch = 0, scratch_wrong = 0;
  double misregistration_mm = 0;  // the tracked poses', summed
  int misregistration_n = 0;
  void add(const Tally& o) {
    frames += o.frames, markers_left += o.markers_left, tracked += o.tracked, tracked_wrong += o.tracked_wrong;
    scratch += o.scratch, scratch_wrong += o.scratch_wrong;
    misregistration_mm += o.misregistration_mm, misregistration_n += o.misregistration_n;
  }
};

// ok and not wrong: the pose the appliance would project.
bool correct(const registration::PoseEstimate& e, const markers::MarkerLayout& layout, const sim::GroundTruth& truth,
             std::span<const int> used, bool& wrong) {
  wrong = false;
  if (e.status != registration::PoseStatus::ok) return false;
  wrong = eval::judge_pose(e.pose, layout, truth, used).wrong;
  return !wrong;
}

struct HandLight {
  int frames = 0;                  // projector frames with the hand in the projector's view
  double lit_pixels = 0;           // projector pixels lit on the hand, mean over those frames
  double light_share = 0;          // of the frame's light on the hand, mean
  double compensation_error = -1;  // the stage's mean |capture - target|, 0-255
};

// The appliance compensating with the hand sweeping; `spread` the occlusion mask's (0: off).
Result<HandLight> project_with_hand(const ApplianceRig& chosen, double seconds, float spread,
                                    const sim::Occluder& hand) {
  eval::VirtualApplianceOptions o;
  o.rig = chosen.file;
  o.rig_name = chosen.name;
  o.seconds = seconds;
  o.real_time = false;
  o.compensation = true;
  o.texture.pattern = compensation::Pattern::uniform;
  o.occluder = hand;
  o.occlusion_spread = spread;
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = rig::virtual_world(chosen.file).frame_rate_hz;
  config.realtime = false;
  auto built = eval::VirtualAppliance::create(o, config);
  if (!built) return built.status();
  eval::VirtualAppliance& v = **built;
  const rig::VirtualWorld& world = v.world();
  // The projector's rays on a grid of every 4th pixel, made once (the projector is
  // coaxial with the RGB camera: its pose is the RGB camera's).
  constexpr int kStep = 4;
  struct Ray {
    int x, y;
    Eigen::Vector3f d;
  };
  std::vector<Ray> rays;
  for (int y = kStep / 2; y < world.projector.height; y += kStep)
    for (int x = kStep / 2; x < world.projector.width; x += kStep)
      if (const auto r = world.projector.ray(Eigen::Vector2d(x, y)))
        rays.push_back({x, y, r->normalized().cast<float>()});
  HandLight out;
  const MonoNs start = v.sim().timing().start_ns;
  v.photon().score_frames_with([&](const pipeline::PoseSample& pose, const hal::BackBuffer& frame) {
    if (pose.display_ns == 0 || !frame.valid()) return;
    const sim::Capsule c = hand.at(static_cast<double>(pose.display_ns - start) * 1e-9, world.rgb_from_left);
    double on_hand = 0, total = 0;
    int hand_pixels = 0, lit = 0;
    for (const Ray& r : rays) {
      const auto* px = reinterpret_cast<const std::uint8_t*>(frame.line(r.y)) + 4 * r.x;  // XRGB8888: B, G, R, X
      const double light = static_cast<double>(px[0]) + px[1] + px[2];
      total += light;
      if (!c.intersect(Eigen::Vector3f::Zero(), r.d)) continue;
      ++hand_pixels;
      on_hand += light;
      lit += std::max({px[0], px[1], px[2]}) > 8 ? 1 : 0;
    }
    if (hand_pixels == 0 || total <= 0) return;
    ++out.frames;
    out.lit_pixels += static_cast<double>(lit) * kStep * kStep;
    out.light_share += on_hand / total;
  });
  std::atomic<bool> stop{false};
  const auto frames = static_cast<std::uint64_t>(seconds * config.frame_rate_hz);
  FABMARK_TRY(v.appliance().run(stop, frames));
  if (out.frames > 0) {
    out.lit_pixels /= out.frames;
    out.light_share /= out.frames;
  }
  if (v.compensation() != nullptr) out.compensation_error = v.compensation()->mean_error();
  return out;
}

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval occlusion [--rig RIG.yaml] [--poses N] [--positions N] [--radius-mm R]\n"
               "                              [--gap-mm G] [--compensation-seconds S] [--quick] [--json]\n"
               "  A hand (a capsule of radius R, G mm in front of the object) swept across the cone in N\n"
               "  positions at each of N poses: the pose rate, wrong poses and misregistration against the\n"
               "  share of the markers facing both cameras that it hides. Then S seconds of the appliance\n"
               "  compensating with the hand sweeping, without and with the occlusion mask: how much of\n"
               "  the projector's light falls on the hand (0 skips it).\n");
  return 2;
}

}  // namespace

int cmd_eval_occlusion(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"quick", "json"});
  if (!args) std::fprintf(stderr, "fabmark eval occlusion: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown(
          {"rig", "poses", "positions", "radius-mm", "gap-mm", "compensation-seconds", "quick", "json"});
      !s) {
    std::fprintf(stderr, "fabmark eval occlusion: %s\n", s.c_str());
    return usage();
  }
  const bool quick = args->has("quick"), json = args->has("json");
  const auto poses_arg = args->integer("poses", quick ? 4 : 12, 1, 360);
  const auto positions_arg = args->integer("positions", quick ? 9 : 21, 3, 1000);
  const auto radius_arg = args->number("radius-mm", 20, 3, 150);
  const auto gap_arg = args->number("gap-mm", 150, 30, 400);
  const auto seconds_arg = args->number("compensation-seconds", quick ? 2 : 8, 0, 600);
  for (const Status& s :
       {poses_arg.status(), positions_arg.status(), radius_arg.status(), gap_arg.status(), seconds_arg.status()}) {
    if (!s) {
      std::fprintf(stderr, "fabmark eval occlusion: %s\n", s.c_str());
      return 2;
    }
  }
  auto chosen = appliance_rig_option(*args, !json);
  if (!chosen) {
    std::fprintf(stderr, "fabmark eval occlusion: %s\n", chosen.status().c_str());
    return 1;
  }
  // The tracker gets the rig file's calibration; the world renders its own truth.
  auto estimated = rig::appliance_calibration(chosen->file, chosen->name);
  if (!estimated) {
    std::fprintf(stderr, "fabmark eval occlusion: %s\n", estimated.status().c_str());
    return 1;
  }
  const rig::VirtualWorld world_rig = rig::virtual_world(chosen->file);
  auto scene = sim::default_scene(world_rig);
  if (!scene) {
    std::fprintf(stderr, "fabmark eval occlusion: %s\n", scene.status().c_str());
    return 1;
  }
  const eval::ProjectionGeometry projection{estimated->projector, estimated->projector_from_left,
                                            world_rig.projector,  world_rig.rgb_from_left,
                                            world_rig.rgb,        world_rig.rgb_from_left};
  const int poses = static_cast<int>(*poses_arg), positions = static_cast<int>(*positions_arg);
  const double radius = *radius_arg, gap = *gap_arg;
  sim::VirtualRig world(world_rig, render::SceneObject(scene->mesh, scene->layout, scene->appearance));
  registration::Registration tracker(estimated->ir, scene->layout, {});
  registration::Registration scratch(estimated->ir, scene->layout, {});
  Tally buckets[kBuckets];
  sim::GroundTruth clear_truth, truth;
  cv::Mat left, right;
  std::uint64_t seed = 1;
  int acquired = 0;
  // The steps span the object's silhouette and the capsule's width on both sides
  // (sweeping_forearm's half-width).
  const double half_width = 0.5 * scene->mesh.bounds().size().cast<double>().norm() + radius;
  for (int k = 0; k < poses; ++k) {
    const double spin = 2 * std::numbers::pi * k / poses;
    const geometry::RigidTransform turn{geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, spin)),
                                        Eigen::Vector3d::Zero()};
    const geometry::RigidTransform pose = scene->trajectory.centre * turn;
    world.set_occluder(std::nullopt);
    world.set_pose(pose);
    world.truth(clear_truth);
    const int facing = eval::markers_facing_both(world_rig.ir, scene->layout, pose, clear_truth);
    // Acquire on the clear view, as the appliance has before a hand comes.
    world.render_ir_pair(true, seed++, left, right);
    tracker.reset();
    const registration::PoseEstimate& first = tracker.process(left, right);
    bool wrong = false;
    acquired += correct(first, scene->layout, clear_truth, tracker.markers_used(), wrong) ? 1 : 0;
    // The forearm of the projection part, held still at each step of its sweep.
    const sim::Occluder forearm = sim::sweeping_forearm(scene->mesh, pose, radius, gap);
    for (int j = 0; j < positions; ++j) {
      const Eigen::Vector3d step(-half_width + 2 * half_width * j / (positions - 1), 0, 0);
      sim::Occluder hand = forearm;
      hand.from_left += step;
      hand.to_left += step;
      hand.sweep_mm.setZero();
      world.set_occluder(hand);
      world.render_ir_pair(true, seed++, left, right);
      world.truth(truth);
      const int left_facing = eval::markers_facing_both(world_rig.ir, scene->layout, pose, truth);
      if (facing == 0) continue;
      const double fraction = 1.0 - static_cast<double>(left_facing) / facing;
      Tally& b = buckets[bucket_of(fraction)];
      ++b.frames;
      b.markers_left += left_facing;
      const registration::PoseEstimate& e = tracker.process(left, right);
      if (correct(e, scene->layout, truth, tracker.markers_used(), wrong)) {
        ++b.tracked;
        const eval::Misregistration m = eval::misregistration(projection, scene->layout, e.pose, pose);
        if (m.mm >= 0) {
          b.misregistration_mm += m.mm;
          ++b.misregistration_n;
        }
      }
      b.tracked_wrong += wrong ? 1 : 0;
      if (wrong) {
        const eval::PoseVerdict v = eval::judge_pose(e.pose, scene->layout, truth, tracker.markers_used());
        std::fprintf(stderr,
                     "\n  pose %d, position %d: the tracker's pose is wrong: %.1f mm off%s, %s path, %zu markers\n", k,
                     j, v.worst_mm, v.unseen_used ? ", a marker no camera sees used" : "",
                     e.tracked ? "tracking" : "search", tracker.markers_used().size());
      }
      scratch.reset();
      const registration::PoseEstimate& s = scratch.estimate(left, right);
      b.scratch += correct(s, scene->layout, truth, scratch.markers_used(), wrong) ? 1 : 0;
      b.scratch_wrong += wrong ? 1 : 0;
    }
    if (!json) std::fprintf(stderr, "\r  pose %d/%d", k + 1, poses);
  }
  if (!json) std::fprintf(stderr, "\n");
  // The projection with the hand sweeping across the cone at its default pose.
  HandLight unmasked, masked;
  const double seconds = *seconds_arg;
  if (seconds > 0) {
    const sim::Occluder hand = sim::sweeping_forearm(scene->mesh, scene->trajectory.centre, radius, gap);
    for (const auto& [spread, into] : {std::pair{0.f, &unmasked}, std::pair{kMaskSpread, &masked}}) {
      if (!json)
        std::fprintf(stderr, "  projecting %.0f s with the hand, mask %s\n", seconds, spread == 0 ? "off" : "on");
      auto r = project_with_hand(*chosen, seconds, spread, hand);
      if (!r) {
        std::fprintf(stderr, "fabmark eval occlusion: %s\n", r.status().c_str());
        return 1;
      }
      *into = *r;
    }
  }
  Tally all;
  for (const Tally& b : buckets) all.add(b);
  const auto rate = [](int n, int of) { return of > 0 ? static_cast<double>(n) / of : 0.0; };
  const auto mean = [](double sum, int n) { return n > 0 ? sum / n : -1.0; };
  if (json) {
    std::printf(
        "{\"poses\": %d, \"positions\": %d, \"radius_mm\": %.1f, \"gap_mm\": %.1f, \"acquired\": %d, \"frames\": %d, "
        "\"tracked_rate\": %.4f, \"tracked_wrong\": %d, \"scratch_rate\": %.4f, \"scratch_wrong\": %d, "
        "\"by_occluded_percent\": [",
        poses, positions, radius, gap, acquired, all.frames, rate(all.tracked, all.frames), all.tracked_wrong,
        rate(all.scratch, all.frames), all.scratch_wrong);
    for (int k = 0; k < kBuckets; ++k) {
      const Tally& b = buckets[k];
      std::printf(
          "%s\n  {\"occluded\": \"%s\", \"frames\": %d, \"markers_left\": %.2f, \"tracked_rate\": %.4f, "
          "\"tracked_wrong\": %d, \"scratch_rate\": %.4f, \"scratch_wrong\": %d, \"misregistration_mm\": %.3f}",
          k ? "," : "", kBucketNames[k], b.frames, mean(b.markers_left, b.frames), rate(b.tracked, b.frames),
          b.tracked_wrong, rate(b.scratch, b.frames), b.scratch_wrong, mean(b.misregistration_mm, b.misregistration_n));
    }
    std::printf("\n]");
    if (seconds > 0) {
      for (const auto& [name, h] : {std::pair{"unmasked", &unmasked}, std::pair{"masked", &masked}})
        std::printf(
            ",\n\"projection_%s\": {\"seconds\": %.1f, \"frames_with_hand\": %d, \"hand_pixels_lit\": %.0f, "
            "\"light_on_hand_share\": %.4f, \"compensation_error\": %.2f}",
            name, seconds, h->frames, h->lit_pixels, h->light_share, h->compensation_error);
    }
    std::printf("}\n");
    return 0;
  }
  std::printf(
      "a %.0f mm hand %.0f mm in front of the cone, swept across it in %d positions at %d poses "
      "(acquired on the clear view at %d of %d)\n",
      radius, gap, positions, poses, acquired, poses);
  std::printf("%10s %7s %13s %10s %7s %10s %7s %17s\n", "occluded %", "frames", "markers left", "tracked", "wrong",
              "scratch", "wrong", "misregistration");
  for (int k = 0; k < kBuckets; ++k) {
    const Tally& b = buckets[k];
    std::printf("%10s %7d %13.1f %9.1f%% %7d %9.1f%% %7d %14.3f mm\n", kBucketNames[k], b.frames,
                mean(b.markers_left, b.frames), 100 * rate(b.tracked, b.frames), b.tracked_wrong,
                100 * rate(b.scratch, b.frames), b.scratch_wrong, mean(b.misregistration_mm, b.misregistration_n));
  }
  std::printf("all: %d frames, tracked %.1f%%, from scratch %.1f%%, wrong poses %d (target 0)\n", all.frames,
              100 * rate(all.tracked, all.frames), 100 * rate(all.scratch, all.frames),
              all.tracked_wrong + all.scratch_wrong);
  if (seconds > 0) {
    std::printf("projecting %.0f s with the hand sweeping across the cone (uniform texture, compensating):\n", seconds);
    std::printf("%10s %17s %18s %20s %20s\n", "mask", "frames with hand", "hand pixels lit", "light on the hand",
                "compensation error");
    for (const auto& [name, h] : {std::pair{"off", &unmasked}, std::pair{"on", &masked}})
      std::printf("%10s %17d %18.0f %19.1f%% %20.2f\n", name, h->frames, h->lit_pixels, 100 * h->light_share,
                  h->compensation_error);
  }
  return 0;
}

}  // namespace fabmark::cli
