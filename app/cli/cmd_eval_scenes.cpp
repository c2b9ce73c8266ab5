// SPDX-License-Identifier: MIT
// `fabmark eval scenes`: the tracker on random scenes it was not tuned on.
//
// Protocol. Each scene draws an object (a ball, a cylinder or a cone of radius
// 30-55 mm, or the Stanford bunny), lays 18 markers of one size (8-14 mm) on it as
// `fabmark layout spread` would (fewer where 18 do not fit), and places it in a uniformly random orientation
// at a uniformly random point of a 150 mm cube about the working centre. The
// virtual rig renders the IR pair with its whole world; the tracker registers it
// from scratch with the IR pair as the rig file's calibration has it. The truth
// only scores: a pose is wrong when a marker the left camera sees is over 5 mm off
// or a marker neither camera sees was used (as `eval pose`). Scenes are counted by
// how many markers face both cameras within 60 degrees and are visible in both
// (the criterion): the target is a pose in at least 90 % of the scenes
// with three or more, and no wrong pose at all.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/rig_option.hpp"
#include "app/eval/pose_verdict.hpp"
#include "app/geometry/primitives.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
#include "app/registration/registration.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/data_file.hpp"

namespace fabmark::cli {
namespace {

using eval::kFacingDeg;
constexpr int kBuckets = 9;  // 0..7 qualifying markers, then 8 or more

struct Bucket {
  int scenes = 0, correct = 0, wrong = 0, uncertain = 0, ambiguous = 0, not_found = 0;
};

struct Scene {
  std::string object;
  geometry::TriangleMesh mesh;
  markers::MarkerLayout layout;
  geometry::RigidTransform pose;
};

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));  // uniform on SO(3) once normalised
  q.normalize();
  return q.toRotationMatrix();
}

Result<Scene> draw_scene(const rig::VirtualWorld& rig, const std::string& bunny_ply, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 3);
  std::uniform_real_distribution<double> radius(30, 55), size(8, 14), offset(-75, 75);
  Scene s;
  const int k = kind(rng);
  const double r = radius(rng);
  if (k == 0) s.object = "ball", s.mesh = geometry::make_ball(r, 128, 64);
  if (k == 1) s.object = "cylinder", s.mesh = geometry::make_cylinder(r, 2 * r, 128);
  if (k == 2) s.object = "cone", s.mesh = geometry::make_cone(r, 2 * r, 128);
  if (k == 3) {
    auto bunny = markers::load_object("bunny", bunny_ply);
    if (!bunny) return bunny.status();
    s.object = "bunny", s.mesh = std::move(*bunny);
  }
  markers::SpreadConfig c;
  c.size_mm = std::round(size(rng));
  c.seed = rng();
  // 18 markers, or as many as fit (a 30 mm cone takes fewer 14 mm markers), as a
  // person running `layout spread` would settle for.
  Result<markers::MarkerLayout> layout = Status::error(ErrorCode::invalid_argument, "no marker count fits");
  // Then smaller markers, where a small ball has no patch flat enough for large ones.
  for (; c.size_mm >= 8 && !layout; c.size_mm -= 2)
    for (c.markers = 18; c.markers >= 6 && !layout; c.markers -= 2)
      layout = markers::spread_markers(s.mesh, s.object, c);
  if (!layout) return layout.status();
  s.layout = std::move(*layout);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Eigen::Vector3d centre = s.mesh.bounds().centre().cast<double>();
  const Eigen::Vector3d at = rig.working_centre_left + Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
  s.pose = {R, at - R * centre};
  return s;
}

int usage() {
  std::fprintf(
      stderr,
      "usage: fabmark eval scenes [--rig RIG.yaml] [--scenes N] [--seed S] [--appearance A] [--quick] [--json]\n"
      "  The tracker on N random scenes (random object, layout, orientation and place in the working\n"
      "  volume); the pose rate against the number of markers facing both cameras.\n");
  return 2;
}

}  // namespace

int cmd_eval_scenes(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"quick", "json"});
  if (!args) std::fprintf(stderr, "fabmark eval scenes: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown({"rig", "scenes", "seed", "appearance", "quick", "json"}); !s) {
    std::fprintf(stderr, "fabmark eval scenes: %s\n", s.c_str());
    return usage();
  }
  const auto count_arg = args->integer("scenes", args->has("quick") ? 40 : 300, 1, 100000);
  const auto seed_arg = args->integer("seed", 1, 0, 1 << 30);
  markers::Appearance appearance = markers::Appearance::naive;
  if (!count_arg || !seed_arg || !markers::parse_appearance(args->get("appearance", "naive"), appearance)) {
    std::fprintf(stderr, "fabmark eval scenes: %s\n",
                 !count_arg  ? count_arg.status().c_str()
                 : !seed_arg ? seed_arg.status().c_str()
                             : "--appearance must be naive, smoothing or covering");
    return 2;
  }
  const int count = static_cast<int>(*count_arg), seed = static_cast<int>(*seed_arg);
  // The tracker gets the rig file's calibration; the world renders its own truth.
  auto chosen = appliance_rig_option(*args, !args->has("json"));
  if (!chosen) {
    std::fprintf(stderr, "fabmark eval scenes: %s\n", chosen.status().c_str());
    return 1;
  }
  auto estimated = rig::stereo_pair(chosen->file, chosen->name);
  if (!estimated) {
    std::fprintf(stderr, "fabmark eval scenes: %s\n", estimated.status().c_str());
    return 1;
  }
  const rig::VirtualWorld world_rig = rig::virtual_world(chosen->file);
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  Bucket buckets[kBuckets];
  sim::GroundTruth truth;
  cv::Mat left, right;
  double registration_ms = 0;
  for (int n = 0; n < count; ++n) {
    auto scene = draw_scene(world_rig, data_file("bunny.ply"), rng);
    if (!scene) {
      std::fprintf(stderr, "fabmark eval scenes: scene %d: %s\n", n, scene.status().c_str());
      return 1;
    }
    sim::VirtualRig world(world_rig, render::SceneObject(scene->mesh, scene->layout, appearance));
    world.set_pose(scene->pose);
    world.render_ir_pair(true, static_cast<std::uint64_t>(n) + 1, left, right);
    world.truth(truth);
    registration::Registration reg(*estimated, scene->layout, {});
    const registration::PoseEstimate& e = reg.estimate(left, right);
    registration_ms += e.timings.total;
    Bucket& b =
        buckets[std::min(kBuckets - 1, eval::markers_facing_both(world_rig.ir, scene->layout, scene->pose, truth))];
    ++b.scenes;
    if (e.status == registration::PoseStatus::ambiguous) {
      ++b.ambiguous;
    } else if (e.status == registration::PoseStatus::not_found) {
      ++b.not_found;
    } else {
      const eval::PoseVerdict verdict = eval::judge_pose(e.pose, scene->layout, truth, reg.markers_used());
      if (e.status == registration::PoseStatus::uncertain) {
        ++b.uncertain;
      } else if (verdict.wrong) {
        ++b.wrong;
        std::fprintf(stderr, "\n  scene %d (%s): wrong pose, %.1f mm off\n", n, scene->object.c_str(),
                     verdict.worst_mm);
      } else {
        ++b.correct;
      }
    }
    if (!args->has("json")) std::fprintf(stderr, "\r  scene %d/%d", n + 1, count);
  }
  if (!args->has("json")) std::fprintf(stderr, "\n");
  Bucket served, all;
  for (int k = 0; k < kBuckets; ++k) {
    for (Bucket* into : {&all, k >= 3 ? &served : nullptr}) {
      if (into == nullptr) continue;
      into->scenes += buckets[k].scenes, into->correct += buckets[k].correct, into->wrong += buckets[k].wrong;
      into->uncertain += buckets[k].uncertain, into->ambiguous += buckets[k].ambiguous;
      into->not_found += buckets[k].not_found;
    }
  }
  const double rate = served.scenes ? static_cast<double>(served.correct) / served.scenes : 0.0;
  if (args->has("json")) {
    std::printf(
        "{\"scenes\": %d, \"seed\": %d, \"appearance\": \"%s\", \"served_scenes\": %d, \"pose_rate_served\": %.4f, "
        "\"wrong\": %d, \"mean_ms\": %.3f, \"by_facing_markers\": [",
        all.scenes, seed, markers::to_string(appearance), served.scenes, rate, all.wrong,
        all.scenes ? registration_ms / all.scenes : 0.0);
    for (int k = 0; k < kBuckets; ++k) {
      const Bucket& b = buckets[k];
      std::printf(
          "%s\n  {\"facing\": \"%d%s\", \"scenes\": %d, \"correct\": %d, \"wrong\": %d, \"uncertain\": %d, "
          "\"ambiguous\": %d, \"not_found\": %d}",
          k ? "," : "", k, k == kBuckets - 1 ? "+" : "", b.scenes, b.correct, b.wrong, b.uncertain, b.ambiguous,
          b.not_found);
    }
    std::printf("\n]}\n");
  } else {
    std::printf("%d random scenes (seed %d, %s): pose against the markers facing both cameras within %.0f deg\n",
                all.scenes, seed, markers::to_string(appearance), kFacingDeg);
    std::printf("%7s %7s %8s %6s %10s %10s %10s %10s\n", "facing", "scenes", "correct", "wrong", "uncertain",
                "ambiguous", "not found", "pose rate");
    for (int k = 0; k < kBuckets; ++k) {
      const Bucket& b = buckets[k];
      std::printf("%6d%s %7d %8d %6d %10d %10d %10d %9.1f%%\n", k, k == kBuckets - 1 ? "+" : " ", b.scenes, b.correct,
                  b.wrong, b.uncertain, b.ambiguous, b.not_found, b.scenes ? 100.0 * b.correct / b.scenes : 0.0);
    }
    std::printf("three or more facing: %d scenes, a correct pose in %.1f%% (target 90%%); wrong poses: %d (target 0)\n",
                served.scenes, 100.0 * rate, all.wrong);
  }
  return 0;
}

}  // namespace fabmark::cli
