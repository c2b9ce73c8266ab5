// SPDX-License-Identifier: MIT
#include "app/cli/placement_held_out.hpp"

#include <string>

#include "app/cli/progress_bar.hpp"
#include "app/placement/rng.hpp"

namespace fabmark::cli {

HeldOutViews make_held_out(const PlacementObject& object, const PlacementOptions& options, int count,
                           std::uint64_t seed) {
  HeldOutViews h;
  placement::ViewpointConfig config = options.views;
  config.count = count;
  h.views = placement::draw_viewpoints(options.rig.ir, options.rig.working_centre_left,
                                       object.mesh.bounds().centre().cast<double>(), config, seed);
  h.table = std::make_unique<placement::VisibilityTable>(object.mesh, object.sites, h.views, options.rig.ir,
                                                         options.detect, options.threads);
  h.model = std::make_unique<placement::FastModel>(object.sites, *h.table, options.fast);
  std::vector<int> seen(h.views.size(), 0);
  for (std::size_t s = 0; s < object.sites.sites.size(); ++s) {
    const std::uint8_t largest = h.table->code(object.sites.sites[s].max_size_mm);
    const std::uint8_t* row = h.table->row(s);
    for (std::size_t v = 0; v < h.views.size(); ++v) seen[v] += row[v] <= largest ? 1 : 0;
  }
  for (const int n : seen) h.servable.push_back(n >= options.fast.min_markers);
  return h;
}

std::vector<placement::PointSet> point_sets(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                                            const std::vector<placement::Genome>& genomes) {
  std::vector<placement::PointSet> sets;
  for (std::size_t o = 0; o < objects.size(); ++o) {
    sets.push_back(placement::PointSet::of(objects[o]->sites, genomes[o]));
    sets.back().index(objects[o]->model->config().distance_tolerance_mm);
  }
  return sets;
}

std::vector<placement::Genome> best_random_genomes(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                                                   const std::vector<int>& markers, const PlacementOptions& options,
                                                   int trials, placement::WorkerPool& pool) {
  std::vector<std::vector<placement::Genome>> drawn(static_cast<std::size_t>(trials));
  std::vector<placement::Fitness> fitness(static_cast<std::size_t>(trials));
  pool.run(static_cast<std::size_t>(trials), [&](std::size_t t, int) {
    for (std::size_t o = 0; o < objects.size(); ++o) {
      placement::Rng rng(options.mgg.seed, 0xb357 + t, o);
      drawn[t].push_back(placement::random_genome(objects[o]->sites, markers[o], options.mgg.gap_mm, rng));
    }
    const auto sets = point_sets(objects, drawn[t]);
    for (std::size_t o = 0; o < objects.size(); ++o) {
      auto scratch = objects[o]->model->make_scratch();
      const placement::Fitness f = objects[o]->model->evaluate(drawn[t][o], all_but(sets, o), scratch);
      fitness[t].valid += f.valid;
      fitness[t].robust += f.robust;
    }
  });
  std::size_t best = 0;
  for (std::size_t t = 1; t < fitness.size(); ++t)
    if (fitness[best] < fitness[t]) best = t;
  return drawn[best];
}

HeldOutScore score_held_out(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                            const std::vector<HeldOutViews>& held_out,
                            const std::vector<markers::MarkerLayout>& layouts,
                            const std::vector<placement::Genome>& genomes, const PlacementOptions& options,
                            placement::WorkerPool& pool, const std::string& label) {
  HeldOutScore score;
  const auto sets = point_sets(objects, genomes);
  // Sensor noise of its own: the held-out renders share no noise with the search's.
  eval::FaithfulConfig faithful = options.faithful;
  faithful.seed += 1'000'003;
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const auto& obj = *objects[o];
    const auto& h = held_out[o];
    const std::vector<markers::MarkerLayout> other_layouts = all_but(layouts, o);
    std::vector<placement::Verdict> verdicts(h.views.size());
    auto scratch = h.model->make_scratch();
    (void)h.model->evaluate(genomes[o], all_but(sets, o), scratch, verdicts);
    ProgressBar bar("  " + label + " " + obj.name + ": held out, render + track");
    const auto results =
        eval::judge_faithfully(options.rig, obj.mesh, layouts[o], h.views, faithful, pool, other_layouts,
                               [&](std::size_t done, std::size_t total) {
                                 bar.update(static_cast<double>(done), static_cast<double>(total),
                                            "viewpoint " + std::to_string(done) + "/" + std::to_string(total));
                               });
    std::vector<bool> faithful_valid, fast_valid;
    int valid = 0;
    for (std::size_t v = 0; v < h.views.size(); ++v) {
      const bool fv = results[v].valid, gv = verdicts[v] == placement::Verdict::valid;
      faithful_valid.push_back(fv);
      fast_valid.push_back(gv);
      valid += fv ? 1 : 0;
      score.valid_servable += fv && h.servable[v] ? 1 : 0;
      score.agree += fv == gv ? 1 : 0;
    }
    score.valid += valid;
    bar.finish(std::to_string(valid) + "/" + std::to_string(h.views.size()) + " valid");
    score.faithful.push_back(std::move(faithful_valid));
    score.fast.push_back(std::move(fast_valid));
  }
  return score;
}

}  // namespace fabmark::cli
