// SPDX-License-Identifier: MIT
// `fabmark eval objects`: several printed objects tracked at once (the paper's
// section 5 names one object as a limit).
//
// Protocol. 1, 2 and 4 objects (--counts), each with its own layout: by default a
// cone (40 mm radius, 80 mm high), a cylinder (30 mm, 70 mm), a ball (35 mm) and a
// smaller cone (30 mm, 60 mm), in that order, each carrying markers of 10 mm laid
// as `fabmark layout spread` lays them (seeds 11, 12, 13, 14); or the layouts of
// --layouts A.yaml,B.yaml,... (their `mesh` names each object; `fabmark place
// --object A,B -o A.yaml,B.yaml` makes layouts meant to be told apart). Each object
// has its own place in the working volume (side by side; four in two rows) and
// its own motion: it sways 25 mm about that place along three axes at its own
// frequencies, spins about its axis and rocks, so objects come within about 40 mm
// of each other and sometimes cover each other's markers. The virtual rig renders
// the IR pair with every object at --rate Hz for --seconds (each frame still at
// its instant: the IR motion blur of one object's motion is not drawn for the
// others). One ObjectsRegistration (every layout, the rig file's calibration)
// sees the pairs in order. As the peer it improves on, one Registration per
// object runs on the same pairs (each detecting the whole frame and seeing every
// other object's rings as clutter).
//
// The truth scores only: an object-frame counts when at least three of its
// markers face both cameras within 60 degrees and are visible in both
// (eval::markers_facing_both, the issues' criterion); its pose is wrong by
// eval::judge_pose; an assignment is wrong when a detection an object's pose rests
// on lies within 3 px of another object's visible marker (3 px: the detector's
// centre is within 0.1 px of the truth, markers README, and rings are over 15 px
// apart). Time: the registration of the frame (every object), on this thread.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/json_text.hpp"
#include "app/cli/rig_option.hpp"
#include "app/eval/pose_verdict.hpp"
#include "app/geometry/primitives.hpp"
#include "app/markers/layout_io.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
#include "app/pipeline/stages.hpp"
#include "app/registration/objects_registration.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/data_file.hpp"

namespace fabmark::cli {
namespace {

constexpr double kAssignmentPx = 3.0;

struct EvalObject {
  std::string name;
  geometry::TriangleMesh mesh;
  markers::MarkerLayout layout;
};

Result<std::vector<EvalObject>> default_objects() {
  struct Shape {
    const char* name;
    geometry::TriangleMesh mesh;
    int markers;
  };
  Shape shapes[] = {{"cone", geometry::make_cone(40, 80, 128), 14},
                    {"cylinder", geometry::make_cylinder(30, 70, 128), 12},
                    {"ball", geometry::make_ball(35, 128, 64), 12},
                    {"small cone", geometry::make_cone(30, 60, 128), 10}};
  std::vector<EvalObject> out;
  std::uint64_t seed = 11;
  for (Shape& s : shapes) {
    markers::SpreadConfig c;
    c.markers = s.markers;
    c.size_mm = 10;
    c.seed = seed++;
    auto layout = markers::spread_markers(s.mesh, s.name, c);
    if (!layout) return Status(layout.status()).prefix("the %s's layout: ", s.name);
    out.push_back({s.name, std::move(s.mesh), std::move(*layout)});
  }
  return out;
}

Result<std::vector<EvalObject>> objects_from_layouts(const std::string& list, const std::string& bunny_ply) {
  std::vector<EvalObject> out;
  for (const std::string& path : split_list(list)) {
    auto layout = markers::read_layout(path);
    if (!layout) return layout.status();
    auto mesh = markers::load_object(layout->mesh, bunny_ply);
    if (!mesh) return Status(mesh.status()).prefix("%s: its mesh '%s': ", path.c_str(), layout->mesh.c_str());
    out.push_back({path, std::move(*mesh), std::move(*layout)});
  }
  if (out.empty())
    return Status::error(ErrorCode::invalid_argument, "--layouts '%s': no layout file named", list.c_str());
  if (out.size() > pipeline::kMaxObjects)
    return Status::error(ErrorCode::invalid_argument, "--layouts: %zu files; at most %zu objects are tracked at once",
                         out.size(), pipeline::kMaxObjects);
  return out;
}

// Object k of n: its place (IR-left frame) and motion at time t. Upright (model +z
// up in the image), facing the rig with a slight tilt back.
geometry::RigidTransform object_pose(const EvalObject& o, std::size_t k, std::size_t n, const Eigen::Vector3d& centre,
                                     double t) {
  Eigen::Vector3d place = centre;
  if (n == 2) place.x() += k == 0 ? -75 : 75;
  if (n > 2) {
    place.x() += (k % 2 == 0) ? -75 : 75;
    place.y() += (k / 2 == 0) ? -60 : 60;
  }
  const double kd = static_cast<double>(k);
  const double w1 = 0.9 + 0.23 * kd, w2 = 1.3 - 0.17 * kd, w3 = 0.7 + 0.11 * kd;  // rad/s
  place += Eigen::Vector3d(25 * std::sin(w1 * t + kd), 18 * std::sin(w2 * t + 2 * kd), 25 * std::sin(w3 * t));
  const double spin = (0.5 + 0.15 * kd) * t * (k % 2 == 0 ? 1 : -1) + kd;
  const double rock = 0.25 + 0.15 * std::sin(0.8 * t + kd);
  const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(rock, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, spin));
  const Eigen::Vector3d middle = o.mesh.bounds().centre().cast<double>();
  return {R, place - R * middle};
}

struct Tally {
  int object_frames = 0, counted = 0, posed = 0, posed_counted = 0, wrong = 0, wrong_assignments = 0;
  int rivalled = 0;  // counted, but refused: another object's layout explained its rings as well
  double error_sum_mm = 0;
  std::vector<double> frame_ms;
  // The peer: one Registration per object.
  int peer_posed_counted = 0, peer_wrong = 0;
  std::vector<double> peer_ms;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i =
      static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), p * static_cast<double>(v.size())));
  return v[i];
}

// Whether the observation at (px, left image or right) is another object's
// visible marker.
bool another_objects(const std::vector<sim::GroundTruth>& truths, std::size_t own, const Eigen::Vector2d& px,
                     bool left) {
  double best = kAssignmentPx;
  std::size_t owner = own;
  for (std::size_t j = 0; j < truths.size(); ++j) {
    for (const sim::MarkerTruth& m : truths[j].markers) {
      if (!(left ? m.left_visible : m.right_visible)) continue;
      const double d = ((left ? m.left_px : m.right_px) - px).norm();
      if (d < best) best = d, owner = j;
    }
  }
  return owner != own;
}

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval objects [--rig RIG.yaml] [--counts 1,2,4] [--layouts A.yaml,B.yaml,...]\n"
               "                            [--seconds S] [--rate HZ] [--quick] [--json]\n"
               "  Several objects tracked at once, each with its own layout and motion: pose rate,\n"
               "  wrong poses, wrong assignments of rings to objects and time per frame, for each\n"
               "  count, beside one tracker per object.\n");
  return 2;
}

}  // namespace

int cmd_eval_objects(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"quick", "json"});
  if (!args) std::fprintf(stderr, "fabmark eval objects: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown({"rig", "counts", "layouts", "seconds", "rate", "bunny", "quick", "json"});
      !s) {
    std::fprintf(stderr, "fabmark eval objects: %s\n", s.c_str());
    return usage();
  }
  const bool quick = args->has("quick"), json = args->has("json");
  const auto seconds_arg = args->number("seconds", quick ? 1.5 : 6, 0.1, 3600);
  const auto rate_arg = args->number("rate", 30, 1, 240);
  for (const Status& s : {seconds_arg.status(), rate_arg.status()}) {
    if (!s) {
      std::fprintf(stderr, "fabmark eval objects: %s\n", s.c_str());
      return 2;
    }
  }
  auto objects =
      args->has("layouts") ? objects_from_layouts(args->get("layouts", ""), bunny_ply(*args)) : default_objects();
  if (!objects) {
    std::fprintf(stderr, "fabmark eval objects: %s\n", objects.status().c_str());
    return 1;
  }
  std::vector<std::size_t> counts;
  const std::string count_list = args->get("counts", "1,2,4");
  for (const std::string& item : split_list(count_list)) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (*end != '\0' || v < 1 || static_cast<std::size_t>(v) > objects->size()) {
      std::fprintf(stderr, "fabmark eval objects: --counts '%s': each count is 1 to %zu (the objects there are)\n",
                   count_list.c_str(), objects->size());
      return 2;
    }
    counts.push_back(static_cast<std::size_t>(v));
  }
  if (counts.empty()) {
    std::fprintf(stderr, "fabmark eval objects: --counts '%s': no count named\n", count_list.c_str());
    return 2;
  }
  auto chosen = appliance_rig_option(*args, !json);
  if (!chosen) {
    std::fprintf(stderr, "fabmark eval objects: %s\n", chosen.status().c_str());
    return 1;
  }
  // The tracker gets the rig file's calibration; the world renders its own truth.
  auto estimated = rig::stereo_pair(chosen->file, chosen->name);
  if (!estimated) {
    std::fprintf(stderr, "fabmark eval objects: %s\n", estimated.status().c_str());
    return 1;
  }
  const rig::VirtualWorld world_rig = rig::virtual_world(chosen->file);
  const int frames = std::max(1, static_cast<int>(std::lround(*seconds_arg * *rate_arg)));
  std::vector<Tally> tallies(counts.size());
  cv::Mat left, right;
  for (std::size_t c = 0; c < counts.size(); ++c) {
    const std::size_t n = counts[c];
    std::vector<markers::MarkerLayout> layouts;
    for (std::size_t k = 0; k < n; ++k) layouts.push_back((*objects)[k].layout);
    sim::VirtualRig world(world_rig, render::SceneObject((*objects)[0].mesh, layouts[0], markers::Appearance::naive));
    for (std::size_t k = 1; k < n; ++k)
      world.add_object(render::SceneObject((*objects)[k].mesh, layouts[k], markers::Appearance::naive));
    registration::ObjectsRegistration tracker(*estimated, layouts);
    std::vector<registration::Registration> peers;
    peers.reserve(n);
    for (std::size_t k = 0; k < n; ++k) peers.emplace_back(*estimated, layouts[k], registration::RegistrationConfig{});
    std::vector<sim::GroundTruth> truths(n);
    Tally& tally = tallies[c];
    for (int f = 0; f < frames; ++f) {
      const double t = f / *rate_arg;
      for (std::size_t k = 0; k < n; ++k)
        world.set_pose(k, object_pose((*objects)[k], k, n, world_rig.working_centre_left, t));
      world.render_ir_pair(true, static_cast<std::uint64_t>(f) + 1, left, right);
      for (std::size_t k = 0; k < n; ++k) world.truth(k, truths[k]);
      const auto t0 = std::chrono::steady_clock::now();
      const auto estimates = tracker.process(left, right);
      tally.frame_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      double peer_ms = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const auto p0 = std::chrono::steady_clock::now();
        const registration::PoseEstimate& e = peers[k].process(left, right);
        peer_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - p0).count();
        const bool counted = eval::markers_facing_both(world_rig.ir, layouts[k], truths[k].pose, truths[k]) >= 3;
        if (e.status != registration::PoseStatus::ok) continue;
        const eval::PoseVerdict v = eval::judge_pose(e.pose, layouts[k], truths[k], peers[k].markers_used());
        if (v.wrong)
          ++tally.peer_wrong;
        else if (counted)
          ++tally.peer_posed_counted;
      }
      tally.peer_ms.push_back(peer_ms);
      for (std::size_t k = 0; k < n; ++k) {
        ++tally.object_frames;
        const bool counted = eval::markers_facing_both(world_rig.ir, layouts[k], truths[k].pose, truths[k]) >= 3;
        tally.counted += counted ? 1 : 0;
        if (counted && tracker.rivalled(k)) ++tally.rivalled;
        if (estimates[k].status != registration::PoseStatus::ok) continue;
        const eval::PoseVerdict v = eval::judge_pose(estimates[k].pose, layouts[k], truths[k], tracker.markers_used(k));
        bool misassigned = false;
        for (const registration::MarkerObservation& o : tracker.observations(k)) {
          misassigned = misassigned || (o.has_left && another_objects(truths, k, o.px_left, true)) ||
                        (o.has_right && another_objects(truths, k, o.px_right, false));
        }
        if (misassigned) ++tally.wrong_assignments;
        if (v.wrong) {
          ++tally.wrong;
          std::fprintf(stderr, "fabmark eval objects: %zu objects, frame %d: object %zu's pose is wrong (%.1f mm)\n", n,
                       f, k, v.worst_mm);
          continue;
        }
        ++tally.posed;
        tally.error_sum_mm += v.mean_mm;
        tally.posed_counted += counted ? 1 : 0;
      }
      if (!json && (f + 1) % 30 == 0) std::fprintf(stderr, "\r%zu objects: frame %d of %d", n, f + 1, frames);
    }
    if (!json) std::fprintf(stderr, "\n");
  }
  const auto rate = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
  if (json) {
    std::printf("{\"seconds\": %s, \"rate_hz\": %s, \"objects\": [", json_number(*seconds_arg).c_str(),
                json_number(*rate_arg).c_str());
    for (std::size_t k = 0; k < objects->size(); ++k)
      std::printf("%s{\"name\": %s, \"markers\": %zu}", k ? ", " : "", json_quote((*objects)[k].name).c_str(),
                  (*objects)[k].layout.markers.size());
    std::printf("], \"counts\": {");
    for (std::size_t c = 0; c < counts.size(); ++c) {
      const Tally& t = tallies[c];
      std::printf(
          "%s\"%zu\": {\"object_frames\": %d, \"counted\": %d, \"pose_rate_pct\": %.2f, \"wrong_poses\": %d, "
          "\"wrong_assignments\": %d, \"refused_as_another_objects\": %d, \"mean_error_mm\": %.4f, \"frame_ms\": "
          "{\"p50\": %.3f, \"p99\": %.3f}, "
          "\"one_tracker_per_object\": {\"pose_rate_pct\": %.2f, \"wrong_poses\": %d, \"frame_ms\": {\"p50\": %.3f, "
          "\"p99\": %.3f}}}",
          c ? ", " : "", counts[c], t.object_frames, t.counted, rate(t.posed_counted, t.counted), t.wrong,
          t.wrong_assignments, t.rivalled, t.posed > 0 ? t.error_sum_mm / t.posed : 0.0, percentile(t.frame_ms, 0.5),
          percentile(t.frame_ms, 0.99), rate(t.peer_posed_counted, t.counted), t.peer_wrong, percentile(t.peer_ms, 0.5),
          percentile(t.peer_ms, 0.99));
    }
    std::printf("}}\n");
    return 0;
  }
  std::printf("%d frames at %g Hz; objects:", frames, *rate_arg);
  for (std::size_t k = 0; k < objects->size(); ++k)
    std::printf("%s %s (%zu markers)", k ? "," : "", (*objects)[k].name.c_str(), (*objects)[k].layout.markers.size());
  std::printf(
      "\n| objects | object-frames | 3+ facing | pose (3+ facing) | wrong poses | wrong assignments | "
      "refused as another's | error | ms/frame p50 | p99 | one tracker per object: pose | wrong | ms p50 | p99 |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t c = 0; c < counts.size(); ++c) {
    const Tally& t = tallies[c];
    std::printf("| %zu | %d | %d | %.1f %% | %d | %d | %d | %.3f mm | %.2f | %.2f | %.1f %% | %d | %.2f | %.2f |\n",
                counts[c], t.object_frames, t.counted, rate(t.posed_counted, t.counted), t.wrong, t.wrong_assignments,
                t.rivalled, t.posed > 0 ? t.error_sum_mm / t.posed : 0.0, percentile(t.frame_ms, 0.5),
                percentile(t.frame_ms, 0.99), rate(t.peer_posed_counted, t.counted), t.peer_wrong,
                percentile(t.peer_ms, 0.5), percentile(t.peer_ms, 0.99));
  }
  std::printf("targets: wrong assignments 0; 4 objects within 4 ms a frame (p99) on one core\n");
  return 0;
}

}  // namespace fabmark::cli
