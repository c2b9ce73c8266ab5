// SPDX-License-Identifier: MIT
// `fabmark eval detection`: how far a marker can tilt away from the camera, on a
// flat and on a curved surface, and still be detected (issue: markers on curved
// surfaces stopped being found beyond 45-50 degrees on a 35 mm sphere).
//
// Protocol. One marker on a plate (flat) or at the pole of a ball (radius 55 and
// 35 mm), its centre on IR-left's optical axis at 400, 500 or 600 mm; its normal
// tilted from the direction to the camera by 0 to 80 degrees, about 8 axes in the
// image plane (every 45 degrees) with the checker turned a different way each time.
// The virtual rig renders IR-left with its whole world (strobe, ambient, sensor
// noise, blur, the printer); the shipping detector runs on the image. Found: a
// detection within 3 px of the true centre's projection. False: a detection farther
// than the ring's apparent radius from it (nothing else in the scene is a marker).
// The simulator's truth only renders and scores; the detector sees only the image.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/detection_plot.hpp"
#include "app/cli/json_text.hpp"
#include "app/cli/rig_option.hpp"
#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/detector.hpp"
#include "app/render/scene_object.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kFoundPx = 3.0;
constexpr int kAxes = 8;  // tilt axes per cell, every 45 degrees

struct Surface {
  const char* name;
  double radius_mm;  // 0: flat
};
constexpr Surface kSurfaces[] = {{"flat", 0}, {"sphere_r55", 55}, {"sphere_r35", 35}};

struct Cell {
  int surface = 0;
  double size_mm = 0, distance_mm = 0, tilt_deg = 0;
  int trials = 0, found = 0;
  [[nodiscard]] double rate() const { return trials ? static_cast<double>(found) / trials : 0.0; }
};

// Model -> IR-left: the marker (model centre c, normal +z, tangent +x) at (0, 0, d),
// its normal tilted by `tilt` from the direction to the camera about the image-plane
// axis at angle `axis`, and turned by `spin` about its normal.
geometry::RigidTransform marker_pose(const Eigen::Vector3d& c, double d, double tilt, double axis, double spin) {
  // Untilted: model +z towards the camera (-z), model +x along image +x.
  const Eigen::Matrix3d facing = geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi, 0, 0));
  const Eigen::Matrix3d tilted =
      geometry::rotation_from_axis_angle(tilt * Eigen::Vector3d(std::cos(axis), std::sin(axis), 0));
  const Eigen::Matrix3d R = tilted * facing * geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, spin));
  return {R, Eigen::Vector3d(0, 0, d) - R * c};
}

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval detection [--rig RIG.yaml] [--appearance naive|smoothing|covering] [--quick]\n"
               "                              [--json] [--plot OUT.png] [--verbose]\n"
               "  The detection rate of one marker against its tilt, on a plate and on balls of radius 55 and\n"
               "  35 mm, for sizes 8-14 mm at 400-600 mm, rendered by the virtual rig.\n");
  return 2;
}

}  // namespace

int cmd_eval_detection(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"quick", "json", "verbose"});
  if (!args) std::fprintf(stderr, "fabmark eval detection: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown({"rig", "appearance", "quick", "json", "plot", "verbose"}); !s) {
    std::fprintf(stderr, "fabmark eval detection: %s\n", s.c_str());
    return usage();
  }
  markers::Appearance appearance = markers::Appearance::naive;
  if (!markers::parse_appearance(args->get("appearance", "naive"), appearance)) {
    std::fprintf(stderr, "fabmark eval detection: --appearance must be naive, smoothing or covering\n");
    return 2;
  }
  const std::string plot = args->get("plot", "eval_detection.png");
  if (const Status s = check_output_file(plot); !s) {
    std::fprintf(stderr, "fabmark eval detection: --plot: %s\n", s.c_str());
    return 1;
  }
  auto world_rig = virtual_world_option(*args);
  if (!world_rig) {
    std::fprintf(stderr, "fabmark eval detection: %s\n", world_rig.status().c_str());
    return 1;
  }
  const bool quick = args->has("quick");
  const bool verbose = args->has("verbose");
  const std::vector<double> sizes = quick ? std::vector<double>{8, 14} : std::vector<double>{8, 10, 12, 14};
  const std::vector<double> distances = quick ? std::vector<double>{500} : std::vector<double>{400, 500, 600};
  const double tilt_step = quick ? 10 : 5;
  const int axes = quick ? 4 : kAxes;
  std::vector<double> tilts;
  for (double t = 0; t <= 80 + 1e-9; t += tilt_step) tilts.push_back(t);

  const geometry::PinholeCamera& camera = world_rig->ir.left;  // the world's truth: it scores only
  markers::MarkerDetector detector({}, camera.width, camera.height);
  std::vector<Cell> cells;
  int images = 0, false_detections = 0;
  const std::size_t total = std::size(kSurfaces) * sizes.size() * distances.size() * tilts.size();
  cv::Mat image;
  for (int s = 0; s < static_cast<int>(std::size(kSurfaces)); ++s) {
    const Surface& surface = kSurfaces[s];
    // Fine facets (under 1.5 degrees on the 35 mm ball): the surface, not the mesh, is measured.
    const geometry::TriangleMesh mesh =
        surface.radius_mm > 0 ? geometry::make_ball(surface.radius_mm, 256, 128) : geometry::make_plate(160, 160, 2);
    const Eigen::Vector3d centre(0, 0, surface.radius_mm);
    for (const double size : sizes) {
      markers::MarkerLayout layout;
      layout.mesh = surface.name;
      markers::MarkerPlacement m;
      m.centre = centre;
      m.size = size;
      layout.markers.push_back(m);
      layout.compute_distances();
      sim::VirtualRig world(*world_rig, render::SceneObject(mesh, layout, appearance));
      for (const double distance : distances) {
        for (const double tilt : tilts) {
          Cell cell{s, size, distance, tilt, 0, 0};
          for (int a = 0; a < axes; ++a) {
            const double axis = 2 * std::numbers::pi * a / axes;
            const double spin = 0.7 * a;  // the checker turned a different way each time
            const geometry::RigidTransform pose = marker_pose(centre, distance, tilt * kDeg, axis, spin);
            world.set_pose(pose);
            const std::uint64_t seed =
                1 + static_cast<std::uint64_t>(cells.size()) * 16 + static_cast<std::uint64_t>(a);
            world.render_ir(sim::CameraId::ir_left, true, seed, image);
            const auto truth_px = camera.project(pose.apply(centre));
            const double radius_px = 0.5 * camera.fx * size / distance;
            bool found = false;
            for (const auto& d : detector.detect(image)) {
              const double off = truth_px ? (d.centre - *truth_px).norm() : 1e9;
              found = found || off <= kFoundPx;
              false_detections += off > radius_px ? 1 : 0;
            }
            ++images;
            ++cell.trials;
            cell.found += found ? 1 : 0;
            if (verbose && !found) {
              const auto& c = detector.counts();
              std::fprintf(stderr,
                           "\n  missed %s %g mm at %g mm, tilt %g, axis %d: contours %d with hole %d, dropped by size "
                           "%d shape %d hole %d offset %d corner %d",
                           surface.name, size, distance, tilt, a, c.contours, c.with_hole, c.size, c.shape, c.hole,
                           c.offset, c.corner);
            }
          }
          cells.push_back(cell);
          if (!args->has("json")) std::fprintf(stderr, "\r  %zu/%zu cells", cells.size(), total);
        }
      }
    }
  }
  if (!args->has("json")) std::fprintf(stderr, "\n");

  // The largest tilt up to which every tilt step is found in at least 90 % of the trials.
  const auto max_tilt = [&](int s, double size, double distance) {
    double best = -1;
    for (const double tilt : tilts) {
      const auto it = std::find_if(cells.begin(), cells.end(), [&](const Cell& c) {
        return c.surface == s && c.size_mm == size && c.distance_mm == distance && c.tilt_deg == tilt;
      });
      if (it == cells.end() || it->rate() < 0.9) break;
      best = tilt;
    }
    return best;
  };
  // Per surface and tilt at 500 mm, all sizes pooled: the table and the plot.
  std::vector<DetectionCurve> curves;
  for (int s = 0; s < static_cast<int>(std::size(kSurfaces)); ++s) {
    DetectionCurve curve{kSurfaces[s].name, {}, {}};
    for (const double tilt : tilts) {
      int n = 0, f = 0;
      for (const auto& c : cells)
        if (c.surface == s && c.tilt_deg == tilt && c.distance_mm == 500) n += c.trials, f += c.found;
      curve.tilt_deg.push_back(tilt);
      curve.rate.push_back(n ? static_cast<double>(f) / n : 0.0);
    }
    curves.push_back(std::move(curve));
  }

  if (args->has("json")) {
    std::printf("{\"appearance\": \"%s\", \"found_within_px\": %.1f, \"images\": %d, \"false_detections\": %d, ",
                markers::to_string(appearance), kFoundPx, images, false_detections);
    std::printf("\"max_tilt_deg\": {");
    for (int s = 0; s < static_cast<int>(std::size(kSurfaces)); ++s) {
      std::printf("%s\"%s\": {", s ? ", " : "", kSurfaces[s].name);
      bool first = true;
      for (const double distance : distances)
        for (const double size : sizes) {
          std::printf("%s\"%g_mm_at_%g_mm\": %s", first ? "" : ", ", size, distance,
                      json_number(max_tilt(s, size, distance), "%g").c_str());
          first = false;
        }
      std::printf("}");
    }
    std::printf("}, \"cells\": [");
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Cell& c = cells[i];
      std::printf(
          "%s\n  {\"surface\": \"%s\", \"size_mm\": %g, \"distance_mm\": %g, \"tilt_deg\": %g, \"trials\": %d, "
          "\"found\": %d, \"rate\": %.4f}",
          i ? "," : "", kSurfaces[c.surface].name, c.size_mm, c.distance_mm, c.tilt_deg, c.trials, c.found, c.rate());
    }
    std::printf("\n]}\n");
  } else {
    std::printf("detection rate of one marker, IR-left, %s appearance, at 500 mm, sizes %g-%g mm pooled\n",
                markers::to_string(appearance), sizes.front(), sizes.back());
    std::printf("(found: a detection within %.0f px of the true centre; %d axes per size)\n", kFoundPx, axes);
    std::printf("tilt deg");
    for (const auto& c : curves) std::printf(" %11s", c.label.c_str());
    std::printf("\n");
    for (std::size_t t = 0; t < tilts.size(); ++t) {
      std::printf("%8g", tilts[t]);
      for (const auto& c : curves) std::printf(" %10.1f%%", 100.0 * c.rate[t]);
      std::printf("\n");
    }
    std::printf("\nlargest tilt found in at least 90%% of trials (and every smaller tilt), degrees\n");
    std::printf("%-12s %8s", "surface", "distance");
    for (const double size : sizes) std::printf(" %6g mm", size);
    std::printf("\n");
    for (int s = 0; s < static_cast<int>(std::size(kSurfaces)); ++s)
      for (const double distance : distances) {
        std::printf("%-12s %5g mm", kSurfaces[s].name, distance);
        for (const double size : sizes) std::printf(" %9g", max_tilt(s, size, distance));
        std::printf("\n");
      }
    std::printf("\nfalse detections: %d in %d images\n", false_detections, images);
  }
  const cv::Mat img = draw_detection_curves(
      curves, "detection rate against tilt at 500 mm (" + std::string(markers::to_string(appearance)) + ")");
  if (const Status s = image::write_image(plot, img); !s) {
    std::fprintf(stderr, "fabmark eval detection: %s\n", s.c_str());
    return 1;
  }
  std::fprintf(stderr, "plot: %s\n", plot.c_str());
  return 0;
}

}  // namespace fabmark::cli
