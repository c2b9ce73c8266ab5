// SPDX-License-Identifier: MIT
// The minimal generation gap model (Satoh 1996, the paper's ref. [30]) as paper
// section 3.2.2 applies it:
//
//   initialise  N_seed individuals of `markers_start` random genes (site, size)
//   loop        N_loop times:
//                 pick two parents at random from the population;
//                 N_family times, cross them over and mutate, giving 2 N_family
//                 children (mutation also adds or removes genes, within
//                 [markers_min, markers_max]);
//                 of the 2 + 2 N_family parents and children, the best and the
//                 next best replace the two parents
//   answer      the population's best
//
// Crossover is spatial: a random plane through the object splits both parents,
// and each child takes one side of one parent and the other side of the other, so
// markers that work together stay together. Children are repaired: overlapping
// markers are dropped, then genes are removed or added at random to stay in the
// count range. Mutation moves each gene with probability 1/k to one of its site's
// nearest neighbours or changes its size by a normal step. Ties between parents and
// children go to the children (drift across plateaus); then to the earlier.
//
// Every random draw comes from an Rng keyed by (seed, loop, family), so a run is
// the same for any thread count, and a resumed one continues the same run.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "app/placement/candidate_sites.hpp"
#include "app/placement/fast_model.hpp"
#include "app/placement/genome.hpp"
#include "app/placement/rng.hpp"
#include "app/placement/worker_pool.hpp"
#include "platform/status.hpp"

namespace fabmark::placement {

struct MggConfig {
  int n_seed = 1000;
  int n_family = 500;
  int n_loop = 3000;
  int markers_min = 15;
  int markers_max = 25;
  int markers_start = 20;
  double gap_mm = 2;  // between ring edges
  double add_probability = 0.15;
  double remove_probability = 0.15;
  double move_share = 0.7;  // of gene mutations; the rest change the size
  double size_step_mm = 1.0;
  std::uint64_t seed = 1;
};

// One object to place: its sites and its fast model.
struct ObjectSpace {
  const CandidateSites* sites = nullptr;
  const FastModel* model = nullptr;
};

struct HistoryPoint {
  Fitness best;
  double mean_valid = 0;
};

// What a checkpoint holds: the run is this state plus the fixed inputs.
struct MggState {
  int loops_done = 0;
  std::vector<Individual> population;
  std::vector<HistoryPoint> history;  // after initialisation, then after each loop
  long long evaluations = 0;
  double seconds = 0;  // spent so far, over all sessions of the run
};

class Mgg {
 public:
  Mgg(std::vector<ObjectSpace> objects, const MggConfig& config, WorkerPool& pool);

  Status check() const;  // the configuration makes sense for these objects
  Result<MggState> initialise();
  // One loop of the model (selection, N_family crossovers, evaluation, replacement).
  void step(MggState& state);

  [[nodiscard]] static const Individual& best(const MggState& state);
  // Evaluates one individual with the fast models (per object and in total).
  void evaluate(Individual& individual, int thread);
  Individual random_individual(Rng& rng) const;

  [[nodiscard]] const MggConfig& config() const noexcept { return config_; }
  [[nodiscard]] std::span<const ObjectSpace> objects() const noexcept { return objects_; }

 private:
  void crossover(const Genome& a, const Genome& b, const CandidateSites& sites, Rng& rng, Genome& first,
                 Genome& second) const;
  void mutate(Genome& g, const CandidateSites& sites, Rng& rng) const;
  void repair(Genome& g, const CandidateSites& sites, Rng& rng) const;
  static HistoryPoint summarise(const std::vector<Individual>& population);

  std::vector<ObjectSpace> objects_;
  MggConfig config_;
  WorkerPool& pool_;
  std::vector<std::vector<FastModel::Scratch>> scratch_;  // [thread][object]
  std::vector<Individual> children_;
};

}  // namespace fabmark::placement
