// SPDX-License-Identifier: MIT
// `fabmark sim render`: writes what the virtual rig sees, frame by frame: the IR
// pair (PNG), depth maps (16-bit PNG, 0.1 mm units) and ground truth (YAML).

#include <cstdio>
#include <opencv2/core.hpp>
#include <string>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/rig_option.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/layout_io.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/atomic_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark sim render [--rig RIG.yaml] [--scene SCENE.yaml] [--out DIR] [--frames N]\n"
               "                          [--seed N] [--appearance naive|smoothing|covering] [--raw] [--force]\n"
               "  Without --rig/--scene: the built-in paper rig and the cone with its test layout at the\n"
               "  working volume's centre. Writes DIR/NNNN_ir_left.png, NNNN_ir_right.png,\n"
               "  NNNN_depth_left.png (uint16, 0.1 mm) and NNNN_truth.yaml. --raw adds NNNN_ir_left.grey and\n"
               "  NNNN_ir_right.grey: the pair as a V4L2 GREY camera delivers it (8 bits, rows of width\n"
               "  bytes, no header), for feeding into a video output (v4l2-ctl --stream-from).\n");
  return 2;
}

Status write_truth(const std::string& path, const sim::GroundTruth& truth, double time_s) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = truth.pose.R(i, j);
  fs << "time_s" << time_s;
  fs << "pose"
     << "{"
     << "R" << cv::Mat(r) << "t" << cv::Mat(cv::Matx31d(truth.pose.t.x(), truth.pose.t.y(), truth.pose.t.z())) << "}";
  fs << "markers"
     << "[";
  for (const auto& m : truth.markers) {
    fs << "{"
       << "centre_left" << cv::Mat(cv::Matx31d(m.centre_left.x(), m.centre_left.y(), m.centre_left.z())) << "left_px"
       << cv::Mat(cv::Matx12d(m.left_px.x(), m.left_px.y())) << "left_visible" << (m.left_visible ? 1 : 0) << "right_px"
       << cv::Mat(cv::Matx12d(m.right_px.x(), m.right_px.y())) << "right_visible" << (m.right_visible ? 1 : 0) << "}";
  }
  fs << "]";
  return write_file_atomic(path, fs.releaseAndGetString());
}

// V4L2_PIX_FMT_GREY: one byte per pixel, bytesperline = width.
Status write_grey(const std::string& path, const cv::Mat& image) {
  if (image.type() != CV_8UC1)
    return Status::error(ErrorCode::unsupported, "%s: --raw writes 8-bit frames; this rig renders %d-bit ones",
                         path.c_str(), image.depth() == CV_16U ? 16 : 8 * static_cast<int>(image.elemSize()));
  const cv::Mat packed = image.isContinuous() ? image : image.clone();
  return write_file_atomic(path, std::span<const unsigned char>(packed.data, packed.total()));
}

cv::Mat depth_image(const render::SurfaceBuffer& s) {
  cv::Mat d(s.height, s.width, CV_16UC1);
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
      d.at<std::uint16_t>(y, x) =
          s.covered(i) ? static_cast<std::uint16_t>(std::min(65535.0f, s.depth[i] * 10.0f)) : std::uint16_t{0};
    }
  }
  return d;
}

}  // namespace

int cmd_sim(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"raw", "force"});
  if (!args) std::fprintf(stderr, "fabmark sim: %s\n", args.status().c_str());
  if (!args || args->positional().size() != 1 || args->positional()[0] != "render") return usage();
  if (Status s = args->reject_unknown({"rig", "scene", "out", "frames", "seed", "appearance", "raw", "force"}); !s) {
    std::fprintf(stderr, "fabmark sim: %s\n", s.c_str());
    return usage();
  }
  auto frames = args->integer("frames", 1, 1, 100000);
  auto seed = args->integer("seed", 1, 0, 1LL << 62);
  if (!frames || !seed) {
    std::fprintf(stderr, "fabmark sim: %s\n", (!frames ? frames.status() : seed.status()).c_str());
    return 2;
  }
  auto rig = virtual_world_option(*args);
  if (!rig) {
    std::fprintf(stderr, "fabmark sim: %s\n", rig.status().c_str());
    return 1;
  }
  auto scene = args->has("scene") ? sim::read_scene(args->get("scene", ""), *rig) : sim::default_scene(*rig);
  if (!scene) {
    std::fprintf(stderr, "fabmark sim: %s\n", scene.status().c_str());
    return 1;
  }
  if (args->has("appearance") && !markers::parse_appearance(args->get("appearance", ""), scene->appearance)) {
    std::fprintf(stderr, "fabmark sim: --appearance %s: expected naive, smoothing or covering\n",
                 args->get("appearance", "").c_str());
    return 2;
  }
  const std::string out = args->get("out", "sim_out");
  if (Status s = prepare_report_folder(out, args->has("force")); !s) {
    std::fprintf(stderr, "fabmark sim: %s\n", s.c_str());
    return 1;
  }
  // The layout the frames show, so `fabmark pose --layout OUT/layout.yaml` can track them.
  if (Status s = markers::write_layout(out + "/layout.yaml", scene->layout); !s) {
    std::fprintf(stderr, "fabmark sim: %s\n", s.c_str());
    return 1;
  }
  const bool raw = args->has("raw");
  sim::VirtualRig world(*rig, render::SceneObject(scene->mesh, scene->layout, scene->appearance));
  world.set_occluder(scene->occluder);  // the scene's hand in the way, if it has one
  sim::GroundTruth truth;
  cv::Mat left, right;
  const double dt = 1.0 / rig->frame_rate_hz;
  for (long long f = 0; f < *frames; ++f) {
    const double t = static_cast<double>(f) * dt;
    world.set_exposure(scene->trajectory, t);
    world.render_ir_pair(true, static_cast<std::uint64_t>(*seed + f), left, right);
    world.truth(truth);
    char stem[64];
    std::snprintf(stem, sizeof stem, "/%04lld_", f);
    const std::string base = out + stem;
    for (const Status& s :
         {image::write_image(base + "ir_left.png", left), image::write_image(base + "ir_right.png", right),
          image::write_image(base + "depth_left.png", depth_image(world.surface(sim::CameraId::ir_left))),
          write_truth(base + "truth.yaml", truth, t), raw ? write_grey(base + "ir_left.grey", left) : Status::ok(),
          raw ? write_grey(base + "ir_right.grey", right) : Status::ok()}) {
      if (!s) {
        std::fprintf(stderr, "\nfabmark sim: %s\n", s.c_str());
        return 1;
      }
    }
    int visible = 0;
    for (const auto& m : truth.markers) visible += (m.left_visible && m.right_visible) ? 1 : 0;
    std::fprintf(stderr, "\rrendering frame %lld/%lld  (%d of %zu markers visible in both cameras)", f + 1, *frames,
                 visible, truth.markers.size());
  }
  std::fprintf(stderr, "\n");
  std::printf("wrote %lld frame(s) to %s\n", *frames, out.c_str());
  return 0;
}

}  // namespace fabmark::cli
