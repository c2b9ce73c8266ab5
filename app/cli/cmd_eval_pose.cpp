// SPDX-License-Identifier: MIT
// `fabmark eval pose`: the paper's pose evaluation (section 4.2, Figs. 7, 8, 10) on
// the virtual rig. For the cone (17 markers) and the bunny (22), each appearance:
//   18 locations  centres of a 3 x 3 x 2 grid of 50 mm cells, cell 5 (the middle
//                 of the near layer) at the rig's working centre, 500 mm away;
//                 grid axes: x along the baseline, z along the pair's bisector
//   13 orientations at cell 5: the base orientation and turns of +-20 and +-40
//                 degrees about each of the grid's three axes
//   10 repeats    independent sensor noise
// Each frame is registered from scratch (no tracking). Reported per case, as mean
// and SD over poses of the per-pose means: (a) reprojection error, the mean
// distance in IR-left px between detected and re-projected marker centres; (b)
// marker position error, the mean distance between the estimated and true 3-D
// centres of the markers the left camera sees (what the paper measured on the
// surface with projected cross-hairs); (c) identifications: correct, ambiguous,
// wrong (a pose with a marker over 5 mm off, or a marker used that neither camera
// sees), not found. The means of (a) and (b) are over the correct frames only, so
// they are reported beside the rates that say how many frames they leave out:
// wrong_rate = wrong / frames, lost_rate = (not found + ambiguous + uncertain) /
// frames (no pose given: the appliance would keep its last one). An uncertain pose
// (fitted, but not fixed well enough to project with) is scored all the same, as
// `uncertain_wrong`: how many wrong poses the trust check kept from the projector.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/eval_plot.hpp"
#include "app/cli/json_text.hpp"
#include "app/cli/rig_option.hpp"
#include "app/eval/pose_verdict.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/layout_io.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
#include "app/registration/registration.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

struct Stat {
  double sum = 0, sum_sq = 0;
  int n = 0;
  void add(double v) { sum += v, sum_sq += v * v, ++n; }
  [[nodiscard]] double mean() const { return n ? sum / n : 0; }
  [[nodiscard]] double sd() const { return n > 1 ? std::sqrt(std::max(0.0, (sum_sq - sum * sum / n) / (n - 1))) : 0; }
};

// A mean over no correct frame is no number: null in JSON, "-" in the table.
std::string mean_sd_json(const Stat& s) {
  if (s.n == 0) return "{\"mean\": null, \"sd\": null}";
  char text[64];
  std::snprintf(text, sizeof text, "{\"mean\": %.4f, \"sd\": %.4f}", s.mean(), s.sd());
  return text;
}
std::string mean_sd_text(const Stat& s) {
  if (s.n == 0) return "-";
  char text[64];
  std::snprintf(text, sizeof text, "%8.3f (SD %5.3f)", s.mean(), s.sd());
  return text;
}

struct CaseResult {
  std::string object, appearance;
  Stat reprojection, position;
  int correct = 0, ambiguous = 0, wrong = 0, not_found = 0, uncertain = 0, uncertain_wrong = 0;
  double registration_ms = 0;
  int frames = 0;
  [[nodiscard]] double wrong_rate() const { return frames ? static_cast<double>(wrong) / frames : 0.0; }
  [[nodiscard]] double lost_rate() const {
    return frames ? static_cast<double>(not_found + ambiguous + uncertain) / frames : 0.0;
  }
};

struct Object {
  std::string name;
  geometry::TriangleMesh mesh;
  markers::MarkerLayout layout;
  Eigen::Vector3d centre;  // model frame: the point placed at each grid location
};

// Grid axes in the IR-left frame: x along the baseline, z along the bisector of
// the two optical axes' directions to the working centre.
Eigen::Matrix3d grid_axes(const rig::VirtualWorld& rig) {
  const Eigen::Vector3d c_right = -(rig.ir.right_from_left.R.transpose() * rig.ir.right_from_left.t);
  const Eigen::Vector3d z = (rig.working_centre_left - 0.5 * c_right).normalized();
  const Eigen::Vector3d x = (c_right - c_right.dot(z) * z).normalized();
  Eigen::Matrix3d axes;
  axes << x, z.cross(x), z;
  return axes;
}

std::vector<geometry::RigidTransform> poses(const rig::VirtualWorld& rig, const Object& obj, bool quick) {
  const Eigen::Matrix3d G = grid_axes(rig);
  // Base orientation: up (+z) to the image's up, tipped 20 degrees towards the
  // cameras, turned so the markers' side faces the pair (as the sim's default).
  const Eigen::Matrix3d base = G *
                               geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2 - 0.35, 0, 0)) *
                               geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, -0.6));
  std::vector<geometry::RigidTransform> out;
  auto place = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& at) { out.push_back({R, at - R * obj.centre}); };
  for (int k = 0; k < 2; ++k)
    for (int j = -1; j <= 1; ++j)
      for (int i = -1; i <= 1; ++i) {
        if (quick && !(j == 0 && (i == 0 || (i == 1 && k == 1) || (i == -1 && k == 0)))) continue;
        place(base, rig.working_centre_left + G * Eigen::Vector3d(50.0 * i, 50.0 * j, 50.0 * k));
      }
  const double angles[4] = {-40, -20, 20, 40};
  if (!quick) place(base, rig.working_centre_left);  // orientation 1: the base
  for (int axis = 0; axis < 3; ++axis)
    for (double a : angles) {
      if (quick && a != 20 && !(axis == 1 && a == -40)) continue;
      const Eigen::Vector3d w = G.col(axis) * (a * std::numbers::pi / 180);
      place(geometry::rotation_from_axis_angle(w) * base, rig.working_centre_left);
    }
  return out;
}

Result<Object> make_object(const std::string& name, const Args& args) {
  Object obj;
  obj.name = name;
  auto mesh = markers::load_object(name, bunny_ply(args));
  if (!mesh) return mesh.status();
  obj.mesh = std::move(*mesh);
  const std::string layout_flag = name + "-layout";
  if (name == "cone" && args.get(layout_flag, "") == "sim") {
    obj.layout = sim::cone_test_layout(obj.mesh);  // the virtual rig's documented test layout
  } else if (args.has(layout_flag)) {
    auto l = markers::read_layout(args.get(layout_flag, ""));
    if (!l) return l.status();
    obj.layout = std::move(*l);
  } else {
    markers::SpreadConfig c;
    // The paper's counts; 12 mm rings on the cone (its sides tilt every marker
    // away from one of the two cameras), 10 mm on the bunny.
    c.markers = name == "cone" ? 17 : 22;
    c.size_mm = name == "cone" ? 12 : 10;
    auto l = markers::spread_markers(obj.mesh, name, c);
    if (!l) return l.status();
    obj.layout = std::move(*l);
  }
  obj.centre = obj.mesh.bounds().centre().cast<double>();
  return obj;
}

// `rig` is the world the virtual rig renders; `estimated` the IR pair as the rig
// file's calibration has it, which is all the tracker is given.
void run_case(const rig::VirtualWorld& rig, const geometry::StereoPair& estimated, const Object& obj,
              markers::Appearance appearance, int repeats, bool quick, bool verbose, const std::string& dump,
              CaseResult& out) {
  sim::VirtualRig world(rig, render::SceneObject(obj.mesh, obj.layout, appearance));
  registration::Registration reg(estimated, obj.layout, {});
  sim::GroundTruth truth;
  cv::Mat left, right;
  const auto list = poses(rig, obj, quick);
  for (std::size_t p = 0; p < list.size(); ++p) {
    world.set_pose(list[p]);
    Stat pose_reprojection, pose_position;
    for (int r = 0; r < repeats; ++r) {
      world.render_ir_pair(true, 1000 * p + static_cast<std::uint64_t>(r) + 1, left, right);
      world.truth(truth);
      if (!dump.empty() && r == 0) {  // the first repeat of every pose, for inspection
        (void)image::write_image(dump + "/" + out.object + "_" + out.appearance + "_" + std::to_string(p) + "_left.png",
                                 left);
        (void)image::write_image(
            dump + "/" + out.object + "_" + out.appearance + "_" + std::to_string(p) + "_right.png", right);
      }
      const registration::PoseEstimate& e = reg.estimate(left, right);
      out.registration_ms += e.timings.total;
      ++out.frames;
      if (verbose) {
        int both = 0;
        for (const auto& t : truth.markers) both += t.left_visible && t.right_visible ? 1 : 0;
        std::fprintf(stderr,
                     "\n    pose %zu repeat %d: %s, visible in both %d, detections %d/%d, stereo %d, identified %d "
                     "(%.2f px), used %zu",
                     p, r, registration::to_string(e.status), both, e.detections_left, e.detections_right,
                     e.stereo_points, e.identified_markers, e.identified_rms_px, reg.markers_used().size());
      }
      if (e.status == registration::PoseStatus::ambiguous) {
        ++out.ambiguous;
        continue;
      }
      if (e.status == registration::PoseStatus::not_found) {
        ++out.not_found;
        continue;
      }
      const eval::PoseVerdict verdict = eval::judge_pose(e.pose, obj.layout, truth, reg.markers_used());
      if (e.status == registration::PoseStatus::uncertain) {
        ++out.uncertain;
        out.uncertain_wrong += verdict.wrong ? 1 : 0;
        continue;
      }
      if (verdict.wrong) {
        ++out.wrong;
        continue;
      }
      ++out.correct;
      pose_reprojection.add(e.reprojection_px);
      if (verdict.seen > 0) pose_position.add(verdict.mean_mm);
    }
    if (pose_reprojection.n > 0) out.reprojection.add(pose_reprojection.mean());
    if (pose_position.n > 0) out.position.add(pose_position.mean());
    std::fprintf(stderr, "\r  %s-%s: pose %zu/%zu", out.object.c_str(), out.appearance.c_str(), p + 1, list.size());
  }
  std::fprintf(stderr, "\n");
}

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval pose [--rig RIG.yaml] [--objects cone,bunny] [--repeats N] [--quick]\n"
               "                         [--cone-layout L.yaml] [--bunny-layout L.yaml] [--bunny PLY]\n"
               "                         [--plot OUT.png] [--json] [--verbose] [--dump DIR [--force]]\n");
  return 2;
}

}  // namespace

int cmd_eval_pose(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"quick", "json", "verbose", "force"});
  if (!args) std::fprintf(stderr, "fabmark eval pose: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown({"rig", "objects", "repeats", "quick", "cone-layout", "bunny-layout",
                                             "bunny", "plot", "json", "verbose", "dump", "force"});
      !s) {
    std::fprintf(stderr, "fabmark eval: %s\n", s.c_str());
    return usage();
  }
  const bool quick = args->has("quick");
  const auto repeats = args->integer("repeats", quick ? 2 : 10, 1, 1000);
  if (!repeats) {
    std::fprintf(stderr, "fabmark eval: %s\n", repeats.status().c_str());
    return 2;
  }
  // The plot and the dump folder are checked before the rig is read and the minutes of tracking.
  const std::string plot = args->get("plot", "eval_pose.png");
  if (const Status s = check_output_file(plot); !s) {
    std::fprintf(stderr, "fabmark eval: --plot: %s\n", s.c_str());
    return 1;
  }
  if (args->has("dump")) {
    if (const Status s = prepare_report_folder(args->get("dump", ""), args->has("force")); !s) {
      std::fprintf(stderr, "fabmark eval: --dump: %s\n", s.c_str());
      return 1;
    }
  }
  // The tracker estimates with the rig file's calibration (without --rig: the
  // virtual rig as calibrate rig measured it); the world renders its own truth.
  auto chosen = appliance_rig_option(*args, true);
  if (!chosen) {
    std::fprintf(stderr, "fabmark eval: %s\n", chosen.status().c_str());
    return 1;
  }
  auto estimated = rig::stereo_pair(chosen->file, chosen->name);
  if (!estimated) {
    std::fprintf(stderr, "fabmark eval: %s\n", estimated.status().c_str());
    return 1;
  }
  const auto rig = std::make_optional(rig::virtual_world(chosen->file));
  std::vector<std::string> names;
  const std::string list = args->get("objects", "cone,bunny");
  for (std::size_t a = 0; a <= list.size();) {
    const std::size_t b = std::min(list.find(',', a), list.size());
    if (b > a) names.push_back(list.substr(a, b - a));
    a = b + 1;
  }
  std::vector<CaseResult> results;
  for (const auto& name : names) {
    auto obj = make_object(name, *args);
    if (!obj) {
      std::fprintf(stderr, "fabmark eval: %s\n", obj.status().c_str());
      return 1;
    }
    for (auto a : {markers::Appearance::naive, markers::Appearance::smoothing, markers::Appearance::covering}) {
      CaseResult r;
      r.object = name;
      r.appearance = markers::to_string(a);
      run_case(*rig, *estimated, *obj, a, static_cast<int>(*repeats), quick, args->has("verbose"),
               args->get("dump", ""), r);
      results.push_back(r);
    }
  }
  std::vector<PlotBar> reprojection, position;
  if (args->has("json")) {
    std::printf("{\"rig\": \"%s\", \"cases\": [", json_escape(chosen->name).c_str());
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      std::printf(
          "%s\n  {\"object\": \"%s\", \"appearance\": \"%s\", \"reprojection_px\": %s, \"position_mm\": %s, "
          "\"identifications\": {\"correct\": %d, \"ambiguous\": %d, \"wrong\": %d, \"not_found\": %d, "
          "\"uncertain\": %d, \"uncertain_wrong\": %d}, "
          "\"wrong_rate\": %.4f, \"lost_rate\": %.4f, \"frames\": %d, \"mean_ms\": %.3f}",
          i ? "," : "", r.object.c_str(), r.appearance.c_str(), mean_sd_json(r.reprojection).c_str(),
          mean_sd_json(r.position).c_str(), r.correct, r.ambiguous, r.wrong, r.not_found, r.uncertain,
          r.uncertain_wrong, r.wrong_rate(), r.lost_rate(), r.frames, r.frames ? r.registration_ms / r.frames : 0.0);
    }
    std::printf("\n]}\n");
  } else {
    // The means are over the correct frames; the two rates beside them say what they leave out.
    std::printf("%-18s %18s %18s %8s %9s %6s %9s %9s %10s %9s %8s\n", "case", "reprojection px", "position mm",
                "correct", "ambiguous", "wrong", "not found", "uncertain", "wrong rate", "lost rate", "ms/frame");
    for (const auto& r : results) {
      std::printf("%-18s %18s %18s %8d %9d %6d %9d %4d (%2d) %9.1f%% %8.1f%% %8.2f\n",
                  (r.object + "-" + r.appearance).c_str(), mean_sd_text(r.reprojection).c_str(),
                  mean_sd_text(r.position).c_str(), r.correct, r.ambiguous, r.wrong, r.not_found, r.uncertain,
                  r.uncertain_wrong, 100.0 * r.wrong_rate(), 100.0 * r.lost_rate(),
                  r.frames ? r.registration_ms / r.frames : 0.0);
    }
    std::printf(
        "means over the correct frames; uncertain (of them wrong): fitted but not trusted, never projected; wrong "
        "rate = wrong / frames, lost rate = (not found + ambiguous + uncertain) / frames\n");
  }
  for (const auto& r : results) {
    reprojection.push_back({r.object + "-" + r.appearance, r.reprojection.mean(), r.reprojection.sd()});
    position.push_back({r.object + "-" + r.appearance, r.position.mean(), r.position.sd()});
  }
  const cv::Mat img = draw_bar_panels(reprojection, "reprojection error, IR-left px (mean, SD)", position,
                                      "marker position error, mm (mean, SD)");
  if (const Status s = image::write_image(plot, img); !s) {
    std::fprintf(stderr, "fabmark eval: %s\n", s.c_str());
    return 1;
  }
  std::fprintf(stderr, "plot: %s\n", plot.c_str());
  int wrong = 0;
  for (const auto& r : results) wrong += r.wrong;
  return wrong == 0 ? 0 : 1;
}

}  // namespace fabmark::cli
