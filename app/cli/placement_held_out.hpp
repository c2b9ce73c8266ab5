// SPDX-License-Identifier: MIT
// `fabmark place`'s held-out score. The search optimises the fast model's verdicts
// on one viewpoint set (make_viewpoints), so a count on that set measures the
// model's errors as much as the layout. Every count reported is therefore also
// taken faithfully (render + track) on a second set of the same working volume,
// drawn independently (draw_viewpoints), against two baselines of the GA layout's
// marker count: the best of 20 random layouts (chosen by the same fast fitness on
// the search's set, as the GA chooses: nothing is chosen on the held-out set) and
// the evenly spread layout.
//
// A held-out viewpoint is servable when some layout could serve it: at least
// `min_markers` candidate sites are detectable in both cameras there at their
// largest size. The others (the rig looks at the base, the object at the edge of
// the image) no layout of these sites can make valid.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "app/cli/placement_setup.hpp"
#include "app/eval/faithful_validity.hpp"
#include "app/placement/fast_model.hpp"
#include "app/placement/genome.hpp"
#include "app/placement/visibility_table.hpp"
#include "app/placement/worker_pool.hpp"

namespace fabmark::cli {

// One object's held-out viewpoints and what the geometry allows there.
struct HeldOutViews {
  std::vector<placement::Viewpoint> views;
  std::vector<bool> servable;  // per view
  std::unique_ptr<placement::VisibilityTable> table;
  std::unique_ptr<placement::FastModel> model;  // the fast verdicts there, for the agreement
};

// Each object's genome as a point set, indexed for the fast model's rival search.
std::vector<placement::PointSet> point_sets(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                                            const std::vector<placement::Genome>& genomes);
// Every element but the o-th: the other objects' sets or layouts.
template <class T>
std::vector<T> all_but(const std::vector<T>& all, std::size_t o) {
  std::vector<T> rest;
  for (std::size_t p = 0; p < all.size(); ++p)
    if (p != o) rest.push_back(all[p]);
  return rest;
}

HeldOutViews make_held_out(const PlacementObject& object, const PlacementOptions& options, int count,
                           std::uint64_t seed);

// Of `trials` random genomes per object with `markers[o]` markers each, the trial
// whose summed fast fitness on the search's viewpoints is highest (ties: the
// earlier trial). Keyed by (seed, trial, object).
std::vector<placement::Genome> best_random_genomes(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                                                   const std::vector<int>& markers, const PlacementOptions& options,
                                                   int trials, placement::WorkerPool& pool);

// A layout set (one per object) judged on the held-out views.
struct HeldOutScore {
  std::vector<std::vector<bool>> faithful;  // per object, per view
  std::vector<std::vector<bool>> fast;
  int valid = 0;           // faithful, all objects
  int valid_servable = 0;  // of those, on servable views
  int agree = 0;           // fast == faithful
};
HeldOutScore score_held_out(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                            const std::vector<HeldOutViews>& held_out,
                            const std::vector<markers::MarkerLayout>& layouts,
                            const std::vector<placement::Genome>& genomes, const PlacementOptions& options,
                            placement::WorkerPool& pool, const std::string& label);

}  // namespace fabmark::cli
