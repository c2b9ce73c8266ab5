// SPDX-License-Identifier: MIT
// `fabmark eval placement`: how often the fast validity model (fast_model.hpp)
// agrees with the faithful one (render the IR pair, track from scratch, compare
// with the truth) on random layouts, the kind the genetic search starts from. For
// each object, `--layouts` random layouts of `--markers` markers (sizes in the
// size range) are judged at every viewpoint both ways; reported per object: the
// agreement, the confusion table, and why the fast model said no where the
// faithful one said yes (and the tracker's status the other way round).
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/placement_setup.hpp"
#include "app/geometry/bvh.hpp"
#include "app/markers/detector.hpp"
#include "app/markers/layout_io.hpp"
#include "app/placement/rng.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval placement [--object cone,bunny] [--layouts N (6)] [--markers N (20)] [--layout "
               "L.yaml] [--json] "
               "[--sweep] [--detections]\n%s",
               placement_option_help());
  return 2;
}

struct Agreement {
  std::string object;
  int both_valid = 0, both_invalid = 0, fast_only = 0, faithful_only = 0;
  std::map<std::string, int> fast_reasons;      // faithful valid, fast not: the fast verdict
  std::map<std::string, int> faithful_reasons;  // fast valid, faithful not: the tracker's outcome
  // Markers in both cameras: the fast model's count against the renderer's truth
  // (in the image, facing, not occluded; what detection can reach at best).
  int fewer_than_truth = 0, more_than_truth = 0;
  [[nodiscard]] int total() const { return both_valid + both_invalid + fast_only + faithful_only; }
  [[nodiscard]] double rate() const { return total() ? static_cast<double>(both_valid + both_invalid) / total() : 0; }
};

// How the fast model's defaults were chosen: its agreement with the faithful
// verdicts already computed, for a grid of detectability and tolerance settings.
void sweep_fast_model(const PlacementObject& o, const PlacementOptions& options,
                      const std::vector<placement::Genome>& genomes,
                      const std::vector<std::vector<eval::FaithfulResult>>& judged) {
  std::printf("%s: fast-model settings against the same faithful verdicts\n", o.name.c_str());
  std::printf("  %6s %8s %8s %8s %8s %10s\n", "tilt", "diam px", "minor px", "tol mm", "spread", "agreement");
  for (double tilt : {65.0, 70.0, 75.0, 80.0})
    for (double diameter : {16.0})
      for (double minor : {12.0, 14.0, 16.0, 18.0, 20.0}) {
        placement::DetectabilityConfig d = options.detect;
        d.max_tilt_rad = tilt * 3.14159265358979 / 180;
        d.min_diameter_px = diameter;
        d.min_minor_px = minor;
        const placement::VisibilityTable table(o.mesh, o.sites, o.views, options.rig.ir, d, options.threads);
        for (double tol : {1.2, 1.6})
          for (double spread : {1.0, 3.0}) {
            placement::FastConfig f = options.fast;
            f.distance_tolerance_mm = tol;
            f.min_spread_mm = spread;
            const placement::FastModel model(o.sites, table, f);
            auto scratch = model.make_scratch();
            int agree = 0, total = 0;
            std::vector<placement::Verdict> verdicts(o.views.size());
            for (std::size_t l = 0; l < genomes.size(); ++l) {
              (void)model.evaluate(genomes[l], {}, scratch, verdicts);
              for (std::size_t v = 0; v < o.views.size(); ++v, ++total)
                agree += (verdicts[v] == placement::Verdict::valid) == judged[l][v].valid ? 1 : 0;
            }
            std::printf("  %6.0f %8.0f %8.0f %8.1f %8.0f %9.1f%%\n", tilt, diameter, minor, tol, spread,
                        100.0 * agree / std::max(1, total));
          }
      }
}

// What the detector really finds, against the geometry the fast model reads: per
// camera and marker, detected (a detection within 3 px of the true centre) or not,
// binned by the tilt between the marker's normal and the ray to the camera; and
// the markers the occlusion ray calls hidden.
void detection_study(const PlacementObject& o, const PlacementOptions& options,
                     const std::vector<placement::Genome>& genomes) {
  constexpr int kBins = 18;  // 5 degrees each
  int seen[kBins] = {}, found[kBins] = {}, hidden = 0, hidden_found = 0;
  int minor_seen[kBins] = {}, minor_found[kBins] = {};  // by apparent minor axis, 3 px bins
  double min_diameter_found = 1e9;
  const geometry::Bvh bvh(o.mesh);
  markers::MarkerDetector left_detector({}, options.rig.ir.left.width, options.rig.ir.left.height);
  markers::MarkerDetector right_detector({}, options.rig.ir.right.width, options.rig.ir.right.height);
  cv::Mat left, right;
  for (std::size_t l = 0; l < genomes.size(); ++l) {
    const markers::MarkerLayout layout = placement::to_layout(o.sites, genomes[l], o.name);
    sim::VirtualRig world(options.rig, render::SceneObject(o.mesh, layout, options.faithful.appearance));
    for (std::size_t v = 0; v < o.views.size(); ++v) {
      world.set_pose(o.views[v].model_to_left);
      world.render_ir_pair(true, options.faithful.seed + v, left, right);
      const auto dl = left_detector.detect(left);
      const auto dr = right_detector.detect(right);
      const geometry::RigidTransform to_left = o.views[v].model_to_left;
      const geometry::RigidTransform to_right = options.rig.ir.right_from_left * to_left;
      for (const auto& m : layout.markers) {
        for (int cam = 0; cam < 2; ++cam) {
          const auto view = placement::view_marker(cam ? options.rig.ir.right : options.rig.ir.left,
                                                   cam ? to_right : to_left, m, bvh, options.detect.margin_px);
          if (!view.in_image || !view.facing) continue;
          bool detected = false;
          for (const auto& d : cam ? dr : dl) detected = detected || (d.centre - view.px).norm() < 3;
          if (view.occluded) {
            ++hidden;
            hidden_found += detected ? 1 : 0;
            continue;
          }
          const int bin = std::min(kBins - 1, static_cast<int>(view.tilt_rad * 180 / 3.14159265358979 / 5));
          ++seen[bin];
          found[bin] += detected ? 1 : 0;
          const double minor = m.size * view.focal_px * std::cos(view.tilt_rad) / view.depth_mm;
          const int mbin = std::min(kBins - 1, static_cast<int>(minor / 3));
          ++minor_seen[mbin];
          minor_found[mbin] += detected ? 1 : 0;
          if (detected) min_diameter_found = std::min(min_diameter_found, m.size * view.focal_px / view.depth_mm);
        }
      }
    }
  }
  std::printf("%s: detection rate by tilt (markers in the image, facing, unoccluded)\n", o.name.c_str());
  for (int b = 0; b < kBins; ++b)
    if (seen[b])
      std::printf("  %2d-%2d deg: %5d of %5d (%.1f%%)\n", 5 * b, 5 * b + 5, found[b], seen[b],
                  100.0 * found[b] / seen[b]);
  std::printf("%s: detection rate by the ring's apparent minor axis\n", o.name.c_str());
  for (int b = 0; b < kBins; ++b)
    if (minor_seen[b])
      std::printf("  %2d-%2d px: %5d of %5d (%.1f%%)\n", 3 * b, 3 * b + 3, minor_found[b], minor_seen[b],
                  100.0 * minor_found[b] / minor_seen[b]);
  std::printf("  occlusion ray says hidden: %d, of which detected %d\n", hidden, hidden_found);
  std::printf("  smallest detected ring: %.1f px\n", min_diameter_found);
}

}  // namespace

int cmd_eval_placement(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "sweep", "detections"});
  if (!args) std::fprintf(stderr, "fabmark eval placement: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  std::set<std::string> known = placement_option_names();
  known.insert({"layouts", "markers", "layout", "json", "sweep", "detections"});
  if (const Status s = args->reject_unknown(known); !s) {
    std::fprintf(stderr, "fabmark eval: %s\n", s.c_str());
    return usage();
  }
  auto options = args->has("object") ? read_placement_options(*args) : [&] {
    auto o = read_placement_options(*args);
    if (o) o->objects = {"cone", "bunny"};
    return o;
  }();
  if (!options) {
    std::fprintf(stderr, "fabmark eval: %s\n", options.status().c_str());
    return 2;
  }
  const auto layouts = args->integer("layouts", 6, 1, 1000);
  const auto count = args->integer("markers", 20, 3, 64);
  if (!layouts || !count) {
    std::fprintf(stderr, "fabmark eval: %s\n", (!layouts ? layouts.status() : count.status()).c_str());
    return 2;
  }
  placement::WorkerPool pool(options->threads);
  std::vector<Agreement> results;
  const bool sweep = args->has("sweep");
  for (const auto& name : options->objects) {
    auto obj = prepare_placement_object(name, *options);
    if (!obj) {
      std::fprintf(stderr, "fabmark eval: %s\n", obj.status().c_str());
      return 1;
    }
    const PlacementObject& o = **obj;
    Agreement a;
    a.object = name;
    auto scratch = o.model->make_scratch();
    std::vector<placement::Genome> genomes;
    std::vector<std::vector<eval::FaithfulResult>> judged;
    std::optional<placement::Genome> given;
    if (args->has("layout")) {
      auto layout = markers::read_layout(args->get("layout", ""));
      if (!layout) {
        std::fprintf(stderr, "fabmark eval: %s\n", layout.status().c_str());
        return 1;
      }
      given = placement::nearest_genome(o.sites, *layout);
    }
    for (long long l = 0; l < (given ? 1 : *layouts); ++l) {
      placement::Rng rng(options->mgg.seed, 0xa9ee, static_cast<std::uint64_t>(l));
      const placement::Genome g =
          given ? *given : placement::random_genome(o.sites, static_cast<int>(*count), options->mgg.gap_mm, rng);
      std::vector<placement::Verdict> verdicts(o.views.size());
      std::vector<int> visible(o.views.size());
      (void)o.model->evaluate(g, {}, scratch, verdicts, visible);
      const auto faithful = eval::judge_faithfully(options->rig, o.mesh, placement::to_layout(o.sites, g, name),
                                                   o.views, options->faithful, pool);
      genomes.push_back(g);
      judged.push_back(faithful);
      for (std::size_t v = 0; v < o.views.size(); ++v) {
        a.fewer_than_truth += visible[v] < faithful[v].visible_both ? 1 : 0;
        a.more_than_truth += visible[v] > faithful[v].visible_both ? 1 : 0;
        const bool fast = verdicts[v] == placement::Verdict::valid, true_valid = faithful[v].valid;
        if (fast && true_valid) ++a.both_valid;
        if (!fast && !true_valid) ++a.both_invalid;
        if (fast && !true_valid) {
          ++a.fast_only;
          ++a.faithful_reasons[faithful[v].status == registration::PoseStatus::ok
                                   ? "tracked, but pose off"
                                   : registration::to_string(faithful[v].status)];
        }
        if (!fast && true_valid) {
          ++a.faithful_only;
          ++a.fast_reasons[placement::to_string(verdicts[v])];
        }
      }
      std::fprintf(stderr, "\r  %s: layout %lld/%lld, agreement so far %.1f%%", name.c_str(), l + 1, *layouts,
                   100 * a.rate());
    }
    std::fprintf(stderr, "\n");
    results.push_back(a);
    if (sweep) sweep_fast_model(o, *options, genomes, judged);
    if (args->has("detections")) detection_study(o, *options, genomes);
  }
  if (args->has("json")) {
    std::printf("{\"cases\": [");
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& a = results[i];
      std::printf(
          "%s\n  {\"object\": \"%s\", \"viewpoints\": %d, \"agreement\": %.4f, \"both_valid\": %d, "
          "\"both_invalid\": %d, \"fast_only\": %d, \"faithful_only\": %d}",
          i ? "," : "", a.object.c_str(), a.total(), a.rate(), a.both_valid, a.both_invalid, a.fast_only,
          a.faithful_only);
    }
    std::printf("\n]}\n");
  } else {
    for (const auto& a : results) {
      std::printf("%s: agreement %.1f%% over %d layout-viewpoints (aim: at least 95%%)\n", a.object.c_str(),
                  100 * a.rate(), a.total());
      std::printf("  both valid %d, both invalid %d, fast only %d, faithful only %d\n", a.both_valid, a.both_invalid,
                  a.fast_only, a.faithful_only);
      std::printf("  markers in both cameras: the fast model counts fewer than the truth at %d, more at %d\n",
                  a.fewer_than_truth, a.more_than_truth);
      for (const auto& [why, n] : a.fast_reasons) std::printf("    faithful valid, fast says %s: %d\n", why.c_str(), n);
      for (const auto& [why, n] : a.faithful_reasons) std::printf("    fast valid, tracker: %s: %d\n", why.c_str(), n);
    }
  }
  return 0;
}

}  // namespace fabmark::cli
