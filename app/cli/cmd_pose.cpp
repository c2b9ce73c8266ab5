// SPDX-License-Identifier: MIT
// `fabmark pose --rig RIG --layout LAYOUT --left IMG --right IMG [--json]`: the
// 6-DOF pose of the object in one IR stereo pair, from scratch (no tracking).
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/json_text.hpp"
#include "app/cli/rig_option.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/layout_io.hpp"
#include "app/registration/registration.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark pose [--rig RIG.yaml] --layout LAYOUT.yaml --left IMG --right IMG [--json] [--verbose]\n"
               "  Without --rig: the built-in paper rig. Images: 8- or 16-bit grey (or colour, converted).\n");
  return 2;
}

// The detector works on 8-bit grey: colour is converted, 16-bit scaled to 8 bits
// by its used range (a 10-bit sensor stored in 16 bits keeps its 0..1023 values).
Result<cv::Mat> load_grey(const std::string& path) {
  auto img = image::read_image(path);
  if (!img) return img.status();
  cv::Mat grey = *img;
  if (grey.channels() == 3) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
  if (grey.channels() == 4) cv::cvtColor(grey, grey, cv::COLOR_BGRA2GRAY);
  if (grey.channels() == 2) {
    cv::Mat planes[2];
    cv::split(grey, planes);
    grey = planes[0];
  }
  if (grey.depth() == CV_16U) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(grey, &lo, &hi);
    const double scale = hi > 1023 ? 255.0 / 65535.0 : 255.0 / 1023.0;
    grey.convertTo(grey, CV_8U, scale);
  }
  return grey;
}

// Why no pose is given, in words a person can act on.
std::string failure_reason(const registration::PoseEstimate& e, const registration::PoseUncertainty& u,
                           std::size_t used) {
  char text[256];
  switch (e.status) {
    case registration::PoseStatus::ok: return "";
    case registration::PoseStatus::ambiguous:
      return "the markers seen fit more than one place on the layout equally well (too few markers, or a "
             "symmetric part of the layout)";
    case registration::PoseStatus::uncertain:
      std::snprintf(text, sizeof text,
                    "the %zu markers used do not fix the pose: 1 sigma %.2f mm at the object's edge%s (more markers, "
                    "or markers not in a line, are needed)",
                    used, u.displacement_mm, u.degenerate ? ", a direction not constrained at all" : "");
      return text;
    case registration::PoseStatus::not_found:
      if (e.detections_left < 3 || e.detections_right < 3)
        return "fewer than 3 markers detected in " + std::string(e.detections_left < 3 ? "IR-left" : "IR-right");
      if (e.stereo_points < 3) return "fewer than 3 markers matched between the two images";
      return "the matched markers fit no place on the layout (another object, or the wrong layout file)";
  }
  return "";
}

}  // namespace

int cmd_pose(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "verbose"});
  if (!args) std::fprintf(stderr, "fabmark pose: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown({"rig", "layout", "left", "right", "json", "verbose"}); !s) {
    std::fprintf(stderr, "fabmark pose: %s\n", s.c_str());
    return usage();
  }
  if (!args->has("layout") || !args->has("left") || !args->has("right")) return usage();
  // The calibrated IR pair: what a real rig measured, never the simulator's truth.
  auto file = appliance_rig_option(*args, !args->has("json"));
  auto rig = file ? rig::stereo_pair(file->file, file->name) : Result<geometry::StereoPair>(file.status());
  auto layout = markers::read_layout(args->get("layout", ""));
  auto left = load_grey(args->get("left", ""));
  auto right = load_grey(args->get("right", ""));
  for (const Status* s : {&rig.status(), &layout.status(), &left.status(), &right.status()}) {
    if (!s->is_ok()) {
      std::fprintf(stderr, "fabmark pose: %s\n", s->c_str());
      return 1;
    }
  }
  if (left->size() != cv::Size(rig->left.width, rig->left.height) ||
      right->size() != cv::Size(rig->right.width, rig->right.height)) {
    std::fprintf(stderr, "fabmark pose: the images are %dx%d and %dx%d; the rig's cameras are %dx%d and %dx%d\n",
                 left->cols, left->rows, right->cols, right->rows, rig->left.width, rig->left.height, rig->right.width,
                 rig->right.height);
    return 1;
  }
  if (args->has("verbose")) {  // what each detector stage kept and dropped
    markers::MarkerDetector det({}, left->cols, left->rows);
    det.detect(*left);
    const auto& c = det.counts();
    std::fprintf(stderr, "contours %d with hole %d: size %d shape %d hole %d offset %d corner %d accepted %d\n",
                 c.contours, c.with_hole, c.size, c.shape, c.hole, c.offset, c.corner, c.accepted);
  }
  registration::Registration reg(*rig, *layout, {});
  const registration::PoseEstimate& e = reg.estimate(*left, *right);
  const auto used = reg.markers_used();
  const auto& R = e.pose.R;
  const auto& t = e.pose.t;
  const registration::PoseUncertainty& u = e.uncertainty;
  const bool has_pose = e.status == registration::PoseStatus::ok || e.status == registration::PoseStatus::uncertain;
  if (args->has("json")) {
    // Documented key by key in app/registration/README.md ("fabmark pose --json").
    std::printf(
        "{\"status\": \"%s\", \"reason\": %s, \"pose\": ", registration::to_string(e.status),
        e.status == registration::PoseStatus::ok ? "null" : json_quote(failure_reason(e, u, used.size())).c_str());
    if (e.status == registration::PoseStatus::ok) {
      std::printf("{\"R\": [");
      for (int i = 0; i < 9; ++i) std::printf("%s%.9f", i ? ", " : "", R(i / 3, i % 3));
      std::printf("], \"t\": [%.6f, %.6f, %.6f]}", t.x(), t.y(), t.z());
    } else {
      std::printf("null");
    }
    std::printf(", \"uncertainty\": ");
    if (has_pose) {
      std::printf(
          "{\"rotation_deg\": %s, \"translation_mm\": %s, \"displacement_mm\": %s, \"noise_px\": %.4f, "
          "\"degenerate\": %s}",
          json_number(u.rotation_deg).c_str(), json_number(u.translation_mm).c_str(),
          json_number(u.displacement_mm).c_str(), u.noise_px, u.degenerate ? "true" : "false");
    } else {
      std::printf("null");
    }
    std::printf(", \"markers\": [");
    for (std::size_t i = 0; i < used.size(); ++i) std::printf("%s%d", i ? ", " : "", used[i]);
    std::printf(
        "], \"reprojection_px\": %.4f, \"rms_px\": %.4f, \"detections\": [%d, %d], \"stereo_points\": %d, "
        "\"time_ms\": %.3f}\n",
        e.reprojection_px, e.rms_px, e.detections_left, e.detections_right, e.stereo_points, e.timings.total);
  } else {
    std::printf("status        %s\n", registration::to_string(e.status));
    if (e.status != registration::PoseStatus::ok)
      std::printf("reason        %s\n", failure_reason(e, u, used.size()).c_str());
    std::printf("detections    left %d, right %d; %d stereo points\n", e.detections_left, e.detections_right,
                e.stereo_points);
    if (e.status == registration::PoseStatus::ok) {
      std::printf(
          "R             [%9.6f %9.6f %9.6f]\n              [%9.6f %9.6f %9.6f]\n"
          "              [%9.6f %9.6f %9.6f]\n",
          R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
      std::printf("t             [%.3f %.3f %.3f] mm\n", t.x(), t.y(), t.z());
    }
    if (has_pose) {
      std::printf("markers       %zu:", used.size());
      for (int i : used) std::printf(" %d", i);
      std::printf("\nreprojection  %.3f px (IR-left mean), %.3f px RMS over both images\n", e.reprojection_px,
                  e.rms_px);
      std::printf("uncertainty   %.3f deg, %.3f mm at the markers' centroid, %.3f mm at the object's edge (1 sigma)\n",
                  u.rotation_deg, u.translation_mm, u.displacement_mm);
    }
    std::printf("time          %.2f ms\n", e.timings.total);
  }
  return e.status == registration::PoseStatus::ok ? 0 : 1;
}

}  // namespace fabmark::cli
