// SPDX-License-Identifier: MIT
#include "app/cli/place_coverage.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "app/cli/placement_report.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/layout_io.hpp"
#include "app/placement/mgg.hpp"

namespace fabmark::cli {

double printed_area_mm2(const markers::MarkerLayout& layout) {
  double area = 0;
  for (const auto& m : layout.markers) area += std::numbers::pi * m.size * m.size / 4;
  return area;
}

namespace {

// What one marker count gives: a layout and its genome on the sites.
struct Candidate {
  markers::MarkerLayout layout;
  placement::Genome genome;
};
using MakeLayout = std::function<Result<Candidate>(int markers)>;

// The GA's answer with exactly `markers` markers.
Result<Candidate> ga_layout(const PlacementObject& obj, const PlacementOptions& options, int markers,
                            placement::WorkerPool& pool) {
  placement::MggConfig config = options.mgg;
  config.markers_min = config.markers_max = config.markers_start = markers;
  placement::Mgg mgg({{&obj.sites, obj.model.get()}}, config, pool);
  FABMARK_TRY(mgg.check());
  auto state = mgg.initialise();
  if (!state) return state.status();
  ProgressBar bar("  GA, " + std::to_string(markers) + " markers");
  while (state->loops_done < config.n_loop) {
    mgg.step(*state);
    bar.update(state->loops_done, config.n_loop,
               "loop " + std::to_string(state->loops_done) + "/" + std::to_string(config.n_loop) + "  best " +
                   std::to_string(placement::Mgg::best(*state).fitness.valid) + "/" + std::to_string(obj.views.size()) +
                   " (fast, searched)");
  }
  bar.finish("best " + std::to_string(placement::Mgg::best(*state).fitness.valid) + " (fast, searched)");
  Candidate c;
  c.genome = placement::Mgg::best(*state).genomes[0];
  c.layout = placement::to_layout(obj.sites, c.genome, obj.name);
  return c;
}

// The spread layout of `markers` markers at `size_mm`, smaller until it fits.
Result<Candidate> spread_layout(const PlacementObject& obj, const PlacementOptions& options, int markers,
                                double size_mm) {
  auto spread = spread_baseline(obj, options, markers, size_mm);
  if (!spread) return spread.status();
  Candidate c;
  c.layout = std::move(*spread);
  c.genome = placement::nearest_genome(obj.sites, c.layout);
  return c;
}

// Bisects [lo, hi] for the fewest markers that reach `needed` valid servable
// viewpoints, trying hi first.
Result<CoverageAnswer> bisect(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                              const std::vector<HeldOutViews>& held_out, const PlacementOptions& options, int needed,
                              int lo, int hi, const MakeLayout& make, const std::string& label,
                              placement::WorkerPool& pool) {
  CoverageAnswer answer;
  // Tries one count: records its step, and makes it the answer when it reaches the
  // coverage (or is the first tried). Says whether it reached it.
  const auto attempt = [&](int markers) -> Result<bool> {
    auto c = make(markers);
    if (!c) {
      Status s = c.status();
      return s.prefix((label + ", " + std::to_string(markers) + " markers: ").c_str());
    }
    HeldOutScore score = score_held_out(objects, held_out, {c->layout}, {c->genome}, options, pool, label);
    CoverageStep step;
    step.markers = markers;
    step.valid_servable = score.valid_servable;
    step.reached = score.valid_servable >= needed;
    step.area_mm2 = printed_area_mm2(c->layout);
    answer.steps.push_back(step);
    std::fprintf(stderr, "%s, %d markers: %d of the servable viewpoints valid (%s)\n", label.c_str(), markers,
                 score.valid_servable, step.reached ? "reached" : "short");
    if (step.reached || answer.steps.size() == 1) {
      answer.reached = step.reached;
      answer.markers = markers;
      answer.layout = std::move(c->layout);
      answer.score = std::move(score);
      answer.area_mm2 = step.area_mm2;
    }
    return step.reached;
  };
  const auto top = attempt(hi);
  if (!top) return top.status();
  if (!*top) return answer;
  int failed = lo - 1, ok = hi;  // the largest count known short, the smallest known to reach
  while (ok - failed > 1) {
    const int mid = failed + (ok - failed) / 2;
    const auto reached = attempt(mid);
    if (!reached) return reached.status();
    (*reached ? ok : failed) = mid;
  }
  return answer;
}

}  // namespace

Result<CoverageResult> search_coverage(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                                       const std::vector<HeldOutViews>& held_out, const PlacementOptions& options,
                                       double coverage, placement::WorkerPool& pool) {
  if (objects.size() != 1)
    return Status::error(ErrorCode::invalid_argument, "--coverage places one object at a time (%zu given)",
                         objects.size());
  CoverageResult r;
  r.coverage = coverage;
  for (const bool s : held_out[0].servable) r.servable += s ? 1 : 0;
  if (r.servable == 0)
    return Status::error(ErrorCode::invalid_argument,
                         "no held-out viewpoint is servable (no 3 candidate sites seen in both cameras)");
  r.surface_mm2 = objects[0]->mesh.surface_area();
  const int needed = static_cast<int>(std::ceil(coverage * r.servable - 1e-9));
  const PlacementObject& obj = *objects[0];
  const int lo = options.mgg.markers_min, hi = options.mgg.markers_max;
  auto ga = bisect(
      objects, held_out, options, needed, lo, hi, [&](int n) { return ga_layout(obj, options, n, pool); }, "GA", pool);
  if (!ga) return ga.status();
  r.ga = std::move(*ga);
  // The spread layout's markers are the GA answer's mean size, as `fabmark place`'s
  // baseline is: the largest size is no better on a curved object (the bunny's
  // spread layout at 14 mm served 198 of 240 where it served 225 at the GA's 9.5).
  double mean_size = 0;
  for (const auto& m : r.ga.layout.markers) mean_size += m.size;
  mean_size /= std::max<std::size_t>(1, r.ga.layout.markers.size());
  auto spread = bisect(
      objects, held_out, options, needed, lo, hi, [&](int n) { return spread_layout(obj, options, n, mean_size); },
      "spread", pool);
  if (!spread) return spread.status();
  r.spread = std::move(*spread);
  return r;
}

namespace {

void print_answer_json(const char* name, const CoverageAnswer& a, double surface_mm2) {
  std::printf(
      " \"%s\": {\"reached\": %s, \"markers\": %d, \"valid_servable\": %d, \"area_mm2\": %.1f, "
      "\"surface_fraction\": %.4f, \"steps\": [",
      name, a.reached ? "true" : "false", a.markers, a.score.valid_servable, a.area_mm2,
      surface_mm2 > 0 ? a.area_mm2 / surface_mm2 : 0.0);
  for (std::size_t i = 0; i < a.steps.size(); ++i)
    std::printf("%s{\"markers\": %d, \"valid_servable\": %d}", i ? ", " : "", a.steps[i].markers,
                a.steps[i].valid_servable);
  std::printf("]}");
}

std::string tried(const CoverageAnswer& a) {
  std::string t;
  for (const auto& s : a.steps)
    t += (t.empty() ? "" : ", ") + std::to_string(s.markers) + (s.reached ? " reached" : " short");
  return t;
}

}  // namespace

int run_place_coverage(const PlacementOptions& options, const std::vector<std::unique_ptr<PlacementObject>>& objects,
                       const std::vector<HeldOutViews>& held_out, double coverage, const std::string& output,
                       const std::string& report, bool json, placement::WorkerPool& pool) {
  auto r = search_coverage(objects, held_out, options, coverage, pool);
  if (!r) {
    std::fprintf(stderr, "fabmark place: %s\n", r.status().c_str());
    return 1;
  }
  if (const Status s = markers::write_layout(output, r->ga.layout); !s) {
    std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
    return 1;
  }
  std::fprintf(stderr, "layout: %s (%d markers)\n", output.c_str(), r->ga.markers);
  std::vector<ViewpointPanel> panels;
  const std::pair<const char*, const CoverageAnswer*> answers[] = {{"GA", &r->ga}, {"spread", &r->spread}};
  for (const auto& [name, a] : answers) {
    ViewpointPanel p;
    p.title = objects[0]->name + " " + name + ", held out, " + std::to_string(a->markers) + " markers";
    p.views = held_out[0].views;
    p.faithful_valid = a->score.faithful[0];
    p.fast_valid = a->score.fast[0];
    panels.push_back(std::move(p));
  }
  const std::string map_png = report + "_viewpoints.png";
  if (const Status s = image::write_image(map_png, draw_viewpoint_maps(panels)); !s) {
    std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
    return 1;
  }
  std::fprintf(stderr, "report: %s\n", map_png.c_str());
  const int needed = static_cast<int>(std::ceil(coverage * r->servable - 1e-9));
  if (json) {
    std::printf("{\"coverage\": %.4f, \"servable\": %d, \"needed\": %d, \"viewpoints\": %zu, \"surface_mm2\": %.1f,\n",
                coverage, r->servable, needed, held_out[0].views.size(), r->surface_mm2);
    print_answer_json("ga", r->ga, r->surface_mm2);
    std::printf(",\n");
    print_answer_json("spread", r->spread, r->surface_mm2);
    std::printf("}\n");
  } else {
    std::printf("coverage %.0f%% of %d servable held-out viewpoints: %d valid needed\n", 100 * coverage, r->servable,
                needed);
    std::printf("%-8s %8s %18s %28s\n", "layout", "markers", "valid of servable", "printed area");
    for (const auto& [name, a] : answers) {
      char area[64];
      std::snprintf(area, sizeof area, "%.0f mm2 (%.1f%% of %.0f)", a->area_mm2,
                    100 * a->area_mm2 / std::max(r->surface_mm2, 1e-9), r->surface_mm2);
      std::printf("%-8s %5d%s %10d / %-5d %28s\n", name, a->markers, a->reached ? "  " : " !", a->score.valid_servable,
                  r->servable, area);
    }
    std::printf("tried: GA %s; spread %s\n", tried(r->ga).c_str(), tried(r->spread).c_str());
  }
  if (!r->ga.reached) {
    std::fprintf(stderr,
                 "fabmark place: no count up to --markers-max %d reaches %.0f%%: %s holds the %d-marker layout, %d of "
                 "%d servable viewpoints valid; raise --markers-max or lower --coverage\n",
                 options.mgg.markers_max, 100 * coverage, output.c_str(), r->ga.markers, r->ga.score.valid_servable,
                 r->servable);
    return 1;
  }
  return 0;
}

}  // namespace fabmark::cli
