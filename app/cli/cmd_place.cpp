// SPDX-License-Identifier: MIT
// `fabmark place`: genetic marker placement (paper section 3.2.2). The search runs
// on the fast validity model; the answer and two baselines of the same marker
// count (random, evenly spread) are then scored the faithful way (render the IR
// pair at every viewpoint, track from scratch, compare with the truth). Writes the
// layout file(s), a viewpoint map and a fitness history (PNG), checkpoints the run
// every --checkpoint-every seconds and on Ctrl-C, and resumes with --resume.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/place_coverage.hpp"
#include "app/cli/placement_held_out.hpp"
#include "app/cli/placement_report.hpp"
#include "app/cli/placement_setup.hpp"
#include "app/cli/progress_bar.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/layout_io.hpp"
#include "app/markers/spread.hpp"
#include "app/placement/checkpoint.hpp"
#include "app/placement/rng.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

// The random baseline of the held-out score: the best of this many layouts.
constexpr int kRandomTrials = 20;

std::atomic<bool> g_interrupted{false};  // set by SIGINT/SIGTERM: checkpoint and stop
extern "C" void on_interrupt(int) { g_interrupted = true; }

int usage() {
  std::fprintf(
      stderr,
      "usage: fabmark place [--object cone|bunny|MESH.ply[,...]] [--seed N] [--n-seed N] [--n-family N]\n"
      "                     [--n-loop N] -o LAYOUT.yaml[,...] [--json] [--report PREFIX]\n"
      "                     [--checkpoint FILE] [--checkpoint-every S] [--resume] [--held-out N]\n"
      "                     [--coverage F]\n%s"
      "  -o                 one layout file per object, comma-separated\n"
      "  --report PREFIX    PREFIX_viewpoints.png and PREFIX_fitness.png (default: the first -o without .yaml)\n"
      "  --checkpoint FILE  (default: the first -o + .ckpt); --resume continues the run saved there, and with a\n"
      "                     larger --n-loop extends a finished one\n"
      "  --held-out N       viewpoints drawn independently of the search's, where every layout is scored\n"
      "                     (default: as many as --viewpoints)\n"
      "  --coverage F       the fewest markers (from --markers-min, default 3 here, to --markers-max) whose\n"
      "                     layout makes F (0.01-1) of the servable held-out viewpoints valid, and the count\n"
      "                     the spread layout needs; one object, no checkpoint\n",
      placement_option_help());
  return 2;
}

std::uint64_t fingerprint(const PlacementOptions& o, const std::vector<std::unique_ptr<PlacementObject>>& objects) {
  placement::Fingerprint f;
  for (const auto& obj : objects) {
    f.add(obj->name.data(), obj->name.size());
    f.add(obj->sites.sites.size());
    f.add(obj->views.size());
    f.add(obj->mesh.triangles.size());
  }
  const auto& m = o.mgg;
  // N_loop is left out: resuming with a larger --n-loop extends a finished run, and
  // since every draw is keyed by (seed, loop, family) the result is the run that
  // asked for that many loops from the start.
  for (double v : {double(m.n_seed),
                   double(m.n_family),
                   double(m.markers_min),
                   double(m.markers_max),
                   double(m.markers_start),
                   m.gap_mm,
                   m.add_probability,
                   m.remove_probability,
                   m.move_share,
                   m.size_step_mm,
                   double(m.seed),
                   o.sites.size_min_mm,
                   o.sites.size_max_mm,
                   o.detect.max_tilt_rad,
                   o.detect.min_diameter_px,
                   o.detect.min_minor_px,
                   o.detect.margin_px,
                   o.fast.distance_tolerance_mm,
                   o.fast.min_spread_mm,
                   double(o.fast.min_markers)})
    f.add(v);
  return f.value();
}

struct Scored {
  std::string name;                            // "GA", "random", "spread"
  std::vector<markers::MarkerLayout> layouts;  // per object
  std::vector<placement::Genome> genomes;      // per object, on the sites
  std::vector<std::vector<eval::FaithfulResult>> faithful;
  std::vector<std::vector<placement::Verdict>> fast;
  int faithful_valid = 0, fast_valid = 0, agree = 0, markers = 0, views = 0;
  bool ok = true;
  std::string why;  // when !ok
};

void score(Scored& s, const PlacementOptions& options, const std::vector<std::unique_ptr<PlacementObject>>& objects,
           placement::WorkerPool& pool) {
  const std::vector<placement::PointSet> sets = point_sets(objects, s.genomes);
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const auto& obj = *objects[o];
    const std::vector<placement::PointSet> others = all_but(sets, o);
    const std::vector<markers::MarkerLayout> other_layouts = all_but(s.layouts, o);
    std::vector<placement::Verdict> verdicts(obj.views.size());
    auto scratch = obj.model->make_scratch();
    const auto fit = obj.model->evaluate(s.genomes[o], others, scratch, verdicts);
    ProgressBar bar("  " + s.name + " " + obj.name + ": render + track");
    auto faithful =
        eval::judge_faithfully(options.rig, obj.mesh, s.layouts[o], obj.views, options.faithful, pool, other_layouts,
                               [&](std::size_t done, std::size_t total) {
                                 bar.update(static_cast<double>(done), static_cast<double>(total),
                                            "viewpoint " + std::to_string(done) + "/" + std::to_string(total));
                               });
    int valid = 0;
    for (const auto& r : faithful) valid += r.valid ? 1 : 0;
    bar.finish(std::to_string(valid) + "/" + std::to_string(obj.views.size()) +
               " valid (fast: " + std::to_string(fit.valid) + ")");
    for (std::size_t v = 0; v < obj.views.size(); ++v) {
      const bool fv = faithful[v].valid, gv = verdicts[v] == placement::Verdict::valid;
      s.faithful_valid += fv ? 1 : 0;
      s.fast_valid += gv ? 1 : 0;
      s.agree += fv == gv ? 1 : 0;
    }
    s.views += static_cast<int>(obj.views.size());
    s.markers += static_cast<int>(s.layouts[o].markers.size());
    s.faithful.push_back(std::move(faithful));
    s.fast.push_back(std::move(verdicts));
  }
}

}  // namespace

int cmd_place(int argc, char** argv) {
  std::vector<char*> rewritten;  // -o is the one short option
  for (int i = 0; i < argc; ++i)
    rewritten.push_back(std::strcmp(argv[i], "-o") == 0 ? const_cast<char*>("--output") : argv[i]);
  auto args = Args::parse(static_cast<int>(rewritten.size()), rewritten.data(), 0, {"json", "resume"});
  if (!args || !args->positional().empty()) {
    if (!args) std::fprintf(stderr, "fabmark place: %s\n", args.status().c_str());
    return usage();
  }
  std::set<std::string> known = placement_option_names();
  known.insert({"output", "json", "report", "checkpoint", "checkpoint-every", "resume", "held-out", "coverage"});
  if (const Status s = args->reject_unknown(known); !s) {
    std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
    return usage();
  }
  auto options = read_placement_options(*args);
  if (!options) {
    std::fprintf(stderr, "fabmark place: %s\n", options.status().c_str());
    return 2;
  }
  const auto outputs = split_list(args->get("output", ""));
  if (outputs.size() != options->objects.size()) {
    std::fprintf(stderr, "fabmark place: -o needs one layout file per object (%zu objects, %zu files)\n",
                 options->objects.size(), outputs.size());
    return usage();
  }
  for (const auto& out : outputs) {  // the search takes minutes: a bad output is said first
    if (Status s = check_output_file(out); !s) {
      std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
      return 2;
    }
  }
  const auto every = args->number("checkpoint-every", 30, 1, 86400);
  if (!every) {
    std::fprintf(stderr, "fabmark place: %s\n", every.status().c_str());
    return 2;
  }
  const auto held_out_count = args->integer("held-out", options->views.count, 1, 4096);
  if (!held_out_count) {
    std::fprintf(stderr, "fabmark place: %s\n", held_out_count.status().c_str());
    return 2;
  }
  const bool coverage_mode = args->has("coverage");
  const auto coverage = args->number("coverage", 0.95, 0.01, 1);
  if (!coverage) {
    std::fprintf(stderr, "fabmark place: %s\n", coverage.status().c_str());
    return 2;
  }
  if (coverage_mode && options->objects.size() != 1) {
    std::fprintf(stderr, "fabmark place: --coverage places one object at a time (%zu given)\n",
                 options->objects.size());
    return 2;
  }
  // The fewest markers a pose needs, unless asked otherwise.
  if (coverage_mode && !args->has("markers-min")) options->mgg.markers_min = options->fast.min_markers;
  std::string stem = outputs.front();
  if (stem.size() > 5 && stem.ends_with(".yaml")) stem.resize(stem.size() - 5);
  const std::string report = args->get("report", stem);
  const std::string checkpoint = args->get("checkpoint", outputs.front() + ".ckpt");

  // A long search must not end in an unwritable path: check the folders first.
  std::vector<std::string> written = outputs;
  written.push_back(checkpoint);
  written.push_back(report + "_viewpoints.png");
  for (const auto& file : written) {
    const std::filesystem::path folder = std::filesystem::path(file).parent_path();
    std::error_code ec;
    if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
      std::fprintf(stderr, "fabmark place: %s: the folder %s does not exist\n", file.c_str(), folder.c_str());
      return 2;
    }
  }

  std::vector<std::unique_ptr<PlacementObject>> objects;
  std::vector<placement::ObjectSpace> spaces;
  std::vector<const placement::CandidateSites*> site_sets;
  for (const auto& name : options->objects) {
    auto obj = prepare_placement_object(name, *options);
    if (!obj) {
      std::fprintf(stderr, "fabmark place: %s\n", obj.status().c_str());
      return 1;
    }
    objects.push_back(std::move(*obj));
    spaces.push_back({&objects.back()->sites, objects.back()->model.get()});
    site_sets.push_back(&objects.back()->sites);
  }
  const std::uint64_t print = fingerprint(*options, objects);
  placement::WorkerPool pool(options->threads);
  const auto held_out_sets = [&] {
    std::vector<HeldOutViews> sets;
    for (const auto& obj : objects)
      sets.push_back(make_held_out(*obj, *options, static_cast<int>(*held_out_count), options->mgg.seed ^ 0x4e1d));
    return sets;
  };
  if (coverage_mode)
    return run_place_coverage(*options, objects, held_out_sets(), *coverage, outputs.front(), report, args->has("json"),
                              pool);
  placement::Mgg mgg(spaces, options->mgg, pool);
  if (const Status s = mgg.check(); !s) {
    std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
    return 2;
  }

  using Clock = std::chrono::steady_clock;
  auto session_start = Clock::now();
  placement::MggState state;
  if (args->has("resume")) {
    auto resumed = placement::read_checkpoint(checkpoint, print, site_sets);
    if (!resumed) {
      std::fprintf(stderr, "fabmark place: %s\n", resumed.status().c_str());
      return 1;
    }
    state = std::move(*resumed);
    if (state.loops_done > options->mgg.n_loop) {
      std::fprintf(stderr,
                   "fabmark place: %s has done %d loops; --n-loop %d would shorten the run (give --n-loop %d or more "
                   "to resume or extend it)\n",
                   checkpoint.c_str(), state.loops_done, options->mgg.n_loop, state.loops_done);
      return 1;
    }
    std::fprintf(stderr, "resumed %s at loop %d of %d (best %d)\n", checkpoint.c_str(), state.loops_done,
                 options->mgg.n_loop, placement::Mgg::best(state).fitness.valid);
  } else {
    std::fprintf(stderr, "initial population: %d random layouts of %d markers...\n", options->mgg.n_seed,
                 options->mgg.markers_start);
    auto init = mgg.initialise();
    if (!init) {
      std::fprintf(stderr, "fabmark place: %s\n", init.status().c_str());
      return 1;
    }
    state = std::move(*init);
  }
  const double seconds_before = state.seconds;
  auto save = [&]() -> bool {
    state.seconds = seconds_before + std::chrono::duration<double>(Clock::now() - session_start).count();
    if (const Status s = placement::write_checkpoint(checkpoint, state, print); !s) {
      std::fprintf(stderr, "\nfabmark place: checkpoint: %s\n", s.c_str());
      return false;
    }
    return true;
  };
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  int views_total = 0;
  for (const auto& obj : objects) views_total += static_cast<int>(obj->views.size());
  ProgressBar bar("MGG");
  auto last_save = Clock::now();
  const long long evals_at_start = state.evaluations;
  while (state.loops_done < options->mgg.n_loop) {
    mgg.step(state);
    const double elapsed = std::chrono::duration<double>(Clock::now() - session_start).count();
    char text[160];
    std::snprintf(text, sizeof text, "loop %d/%d  best %d/%d valid  %.0f evals/s", state.loops_done,
                  options->mgg.n_loop, placement::Mgg::best(state).fitness.valid, views_total,
                  elapsed > 0 ? static_cast<double>(state.evaluations - evals_at_start) / elapsed : 0.0);
    bar.update(state.loops_done, options->mgg.n_loop, text);
    if (g_interrupted) {
      const bool saved = save();
      std::fprintf(stderr, "\ninterrupted at loop %d; %s\n", state.loops_done,
                   saved ? ("resume with the same command and --resume (" + checkpoint + ")").c_str()
                         : "the checkpoint could not be written");
      return 130;
    }
    if (Clock::now() - last_save > std::chrono::duration<double>(*every)) {
      if (!save()) return 1;
      last_save = Clock::now();
    }
  }
  if (!save()) return 1;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const placement::Individual& best = placement::Mgg::best(state);
  bar.finish("best " + std::to_string(best.fitness.valid) + "/" + std::to_string(views_total) + " valid (fast)");

  // The answer and the baselines, scored both ways.
  std::vector<Scored> scored(3);
  scored[0].name = "GA";
  scored[1].name = "random";
  scored[2].name = "spread";
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const auto& obj = *objects[o];
    const placement::Genome& g = best.genomes[o];
    scored[0].genomes.push_back(g);
    scored[0].layouts.push_back(placement::to_layout(obj.sites, g, obj.name));
    placement::Rng rng(options->mgg.seed, 0xba5e, o);
    scored[1].genomes.push_back(
        placement::random_genome(obj.sites, static_cast<int>(g.size()), options->mgg.gap_mm, rng));
    scored[1].layouts.push_back(placement::to_layout(obj.sites, scored[1].genomes.back(), obj.name));
    double mean_size = 0;
    for (const auto& gene : g) mean_size += gene.size_mm;
    mean_size /= std::max<std::size_t>(1, g.size());
    auto spread = spread_baseline(obj, *options, static_cast<int>(g.size()), mean_size);
    if (!spread) {
      scored[2].ok = false;
      scored[2].why = spread.status().message();
      continue;
    }
    scored[2].layouts.push_back(*spread);
    scored[2].genomes.push_back(placement::nearest_genome(obj.sites, *spread));
  }
  for (std::size_t o = 0; o < objects.size(); ++o) {
    if (const Status s = markers::write_layout(outputs[o], scored[0].layouts[o]); !s) {
      std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
      return 1;
    }
    std::fprintf(stderr, "layout: %s (%zu markers)\n", outputs[o].c_str(), scored[0].layouts[o].markers.size());
  }
  std::fprintf(stderr, "scoring the layout and the baselines the faithful way (%d renders each)...\n", views_total);
  for (auto& s : scored)
    if (s.ok) score(s, *options, objects, pool);

  // The held-out score: the counts the search never saw.
  std::fprintf(stderr, "held out: %lld viewpoints per object drawn independently; the best of %d random layouts...\n",
               *held_out_count, kRandomTrials);
  const std::vector<HeldOutViews> held_out = held_out_sets();
  int held_out_views = 0, servable = 0;
  for (const auto& h : held_out) {
    held_out_views += static_cast<int>(h.views.size());
    for (const bool s : h.servable) servable += s ? 1 : 0;
  }
  std::vector<int> counts;
  for (const auto& g : scored[0].genomes) counts.push_back(static_cast<int>(g.size()));
  Scored best_random;
  best_random.name = "best random";
  best_random.genomes = best_random_genomes(objects, counts, *options, kRandomTrials, pool);
  for (std::size_t o = 0; o < objects.size(); ++o)
    best_random.layouts.push_back(placement::to_layout(objects[o]->sites, best_random.genomes[o], objects[o]->name));
  const HeldOutScore held_ga =
      score_held_out(objects, held_out, scored[0].layouts, scored[0].genomes, *options, pool, "GA");
  const HeldOutScore held_random =
      score_held_out(objects, held_out, best_random.layouts, best_random.genomes, *options, pool, "best random");
  HeldOutScore held_spread;
  if (scored[2].ok)
    held_spread = score_held_out(objects, held_out, scored[2].layouts, scored[2].genomes, *options, pool, "spread");

  std::vector<ViewpointPanel> panels;
  const std::pair<const Scored*, const HeldOutScore*> held_panels[] = {
      {&scored[0], &held_ga}, {&best_random, &held_random}, {&scored[2], &held_spread}};
  for (const auto& [s, h] : held_panels) {
    if (!s->ok) continue;
    for (std::size_t o = 0; o < objects.size(); ++o) {
      ViewpointPanel p;
      p.title =
          objects[o]->name + " " + s->name + ", held out, " + std::to_string(s->layouts[o].markers.size()) + " markers";
      p.views = held_out[o].views;
      p.faithful_valid = h->faithful[o];
      p.fast_valid = h->fast[o];
      panels.push_back(std::move(p));
    }
  }
  for (const auto& s : scored) {
    if (!s.ok) continue;
    for (std::size_t o = 0; o < objects.size(); ++o) {
      ViewpointPanel p;
      p.title =
          objects[o]->name + " " + s.name + ", searched, " + std::to_string(s.layouts[o].markers.size()) + " markers";
      p.views = objects[o]->views;
      for (std::size_t v = 0; v < p.views.size(); ++v) {
        p.faithful_valid.push_back(s.faithful[o][v].valid);
        p.fast_valid.push_back(s.fast[o][v] == placement::Verdict::valid);
      }
      panels.push_back(std::move(p));
    }
  }
  const std::string map_png = report + "_viewpoints.png", history_png = report + "_fitness.png";
  for (const auto& [path, img] : {std::pair{map_png, draw_viewpoint_maps(panels)},
                                  std::pair{history_png, draw_fitness_history(state.history, views_total)}}) {
    if (const Status s = image::write_image(path, img); !s) {
      std::fprintf(stderr, "fabmark place: %s\n", s.c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "report: %s, %s\n", map_png.c_str(), history_png.c_str());
  const double eps = state.seconds > 0 ? static_cast<double>(state.evaluations) / state.seconds : 0;
  if (args->has("json")) {
    auto agree = [&](const Scored& s) { return s.ok && s.views ? static_cast<double>(s.agree) / s.views : 0.0; };
    std::printf("{\"objects\": [");
    for (std::size_t o = 0; o < objects.size(); ++o) std::printf("%s\"%s\"", o ? ", " : "", objects[o]->name.c_str());
    std::printf(
        "], \"viewpoints\": %d, \"valid_viewpoints\": %d, \"markers\": %d, \"seconds\": %.1f, "
        "\"evaluations\": %lld, \"evaluations_per_second\": %.0f, \"loops\": %d,\n",
        scored[0].views, scored[0].faithful_valid, scored[0].markers, state.seconds, state.evaluations, eps,
        state.loops_done);
    std::printf(" \"baselines\": {\"random\": %d, \"spread\": %d},\n", scored[1].faithful_valid,
                scored[2].ok ? scored[2].faithful_valid : -1);
    std::printf(" \"fast_valid\": {\"ga\": %d, \"random\": %d, \"spread\": %d},\n", scored[0].fast_valid,
                scored[1].fast_valid, scored[2].ok ? scored[2].fast_valid : -1);
    std::printf(" \"agreement\": {\"ga\": %.4f, \"random\": %.4f, \"spread\": %.4f},\n", agree(scored[0]),
                agree(scored[1]), agree(scored[2]));
    const int spread_valid = scored[2].ok ? held_spread.valid : -1;
    const int spread_invalid = scored[2].ok ? servable - held_spread.valid_servable : -1;
    std::printf(
        " \"held_out\": {\"viewpoints\": %d, \"servable\": %d, \"ga\": %d, \"best_random\": %d, \"spread\": %d,\n"
        "  \"invalid_servable\": {\"ga\": %d, \"best_random\": %d, \"spread\": %d},\n"
        "  \"agreement\": {\"ga\": %.4f, \"best_random\": %.4f, \"spread\": %.4f}}}\n",
        held_out_views, servable, held_ga.valid, held_random.valid, spread_valid, servable - held_ga.valid_servable,
        servable - held_random.valid_servable, spread_invalid, static_cast<double>(held_ga.agree) / held_out_views,
        static_cast<double>(held_random.agree) / held_out_views,
        scored[2].ok ? static_cast<double>(held_spread.agree) / held_out_views : 0.0);
  } else {
    std::printf("%-8s %8s %16s %12s %10s\n", "layout", "markers", "valid (faithful)", "valid (fast)", "agreement");
    for (const auto& s : scored) {
      if (!s.ok) {
        std::printf("%-8s  could not be made: %s\n", s.name.c_str(), s.why.c_str());
        continue;
      }
      std::printf("%-8s %8d %9d / %-4d %7d / %-4d %9.1f%%\n", s.name.c_str(), s.markers, s.faithful_valid, s.views,
                  s.fast_valid, s.views, s.views ? 100.0 * s.agree / s.views : 0.0);
    }
    std::printf(
        "\nheld out: %d viewpoints the search never saw, %d of them servable (>= %d sites seen in both cameras)\n",
        held_out_views, servable, options->fast.min_markers);
    std::printf("%-12s %8s %16s %20s\n", "layout", "markers", "valid (faithful)", "invalid of servable");
    for (const auto& [s, h] : held_panels) {
      if (!s->ok) continue;
      int markers = 0;
      for (const auto& l : s->layouts) markers += static_cast<int>(l.markers.size());
      std::printf("%-12s %8d %9d / %-4d %13d / %-4d\n", s->name.c_str(), markers, h->valid, held_out_views,
                  servable - h->valid_servable, servable);
    }
    std::printf("search: %d loops, %lld evaluations in %.1f s (%.0f per second)\n", state.loops_done, state.evaluations,
                state.seconds, eps);
  }
  return 0;
}

}  // namespace fabmark::cli
