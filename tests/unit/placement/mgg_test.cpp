// SPDX-License-Identifier: MIT
#include "app/placement/mgg.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/markers/spread.hpp"
#include "app/placement/rng.hpp"
#include "placement_fixture.hpp"

namespace fabmark::placement {
namespace {

MggConfig small_config() {
  MggConfig c;
  c.n_seed = 16;
  c.n_family = 6;
  c.n_loop = 25;
  c.markers_min = 6;
  c.markers_max = 12;
  c.markers_start = 9;
  c.seed = 42;
  return c;
}

bool no_overlaps(const CandidateSites& sites, const Genome& g, double gap) {
  for (std::size_t i = 0; i < g.size(); ++i)
    for (std::size_t j = i + 1; j < g.size(); ++j)
      if (overlaps(sites, g[i], g[j], gap)) return false;
  return true;
}

MggState run(const testing::ConeProblem& p, const MggConfig& c, int threads, int loops) {
  WorkerPool pool(threads);
  Mgg mgg({{&p.sites, p.model.get()}}, c, pool);
  auto state = mgg.initialise();
  EXPECT_TRUE(state) << state.status().c_str();
  for (int i = 0; i < loops; ++i) mgg.step(*state);
  return std::move(*state);
}

TEST(Mgg, KeepsThePopulationSizeTheGeneBoundsAndItsBest) {
  const testing::ConeProblem p(32);
  const MggConfig c = small_config();
  WorkerPool pool(2);
  Mgg mgg({{&p.sites, p.model.get()}}, c, pool);
  auto state = mgg.initialise();
  ASSERT_TRUE(state) << state.status().c_str();
  ASSERT_EQ(state->population.size(), 16u);
  for (const auto& ind : state->population) EXPECT_EQ(ind.genomes.at(0).size(), 9u);
  Fitness best = Mgg::best(*state).fitness;
  auto scratch = p.model->make_scratch();
  for (int loop = 0; loop < c.n_loop; ++loop) {
    const auto before = state->population;
    mgg.step(*state);
    ASSERT_EQ(state->population.size(), 16u);
    // Only the two parents' places change, and the two that take them are at
    // least as good as the parents were (the parents are in the family).
    int changed = 0;
    long long sum_before = 0, sum_after = 0;
    for (std::size_t i = 0; i < before.size(); ++i) {
      if (before[i].genomes != state->population[i].genomes) ++changed;
      sum_before += before[i].fitness.valid;
      sum_after += state->population[i].fitness.valid;
    }
    EXPECT_LE(changed, 2);
    EXPECT_GE(sum_after, sum_before);
    for (const auto& ind : state->population) {
      const auto& g = ind.genomes[0];
      EXPECT_GE(static_cast<int>(g.size()), c.markers_min);
      EXPECT_LE(static_cast<int>(g.size()), c.markers_max);
      EXPECT_TRUE(no_overlaps(p.sites, g, c.gap_mm));
      for (const Gene& gene : g) {
        EXPECT_GE(gene.size_mm, p.sites.size_min_mm - 1e-4);
        EXPECT_LE(gene.size_mm, p.sites.sites[gene.site].max_size_mm + 1e-4);
      }
    }
    const Fitness now = Mgg::best(*state).fitness;
    EXPECT_GE(now, best);  // elitism: the best never gets lost
    best = now;
    // The stored fitness is the model's.
    const auto& top = Mgg::best(*state);
    EXPECT_EQ(p.model->evaluate(top.genomes[0], {}, scratch), top.fitness);
  }
  EXPECT_EQ(state->evaluations, 16 + 25 * 12);
  EXPECT_EQ(state->history.size(), 26u);
}

// The layouts `fabmark place` scores the GA against, built here the same way
// (cmd_place.cpp) for a genome of `g`'s marker count: random sites and sizes, and
// the farthest-point spread at the GA's mean size (0.5 mm smaller until it fits).
Genome random_baseline(const CandidateSites& sites, const Genome& g, double gap_mm, std::uint64_t stream) {
  Rng rng(7, 0xba5e, stream);  // a stream the search never draws from
  return random_genome(sites, static_cast<int>(g.size()), gap_mm, rng);
}

Genome spread_baseline(const testing::ConeProblem& p, const Genome& g) {
  double mean_size = 0;
  for (const Gene& gene : g) mean_size += gene.size_mm;
  mean_size /= static_cast<double>(g.size());
  markers::SpreadConfig sc;
  sc.markers = static_cast<int>(g.size());
  for (double size = std::round(mean_size * 2) / 2; size >= p.sites.size_min_mm - 1e-9; size -= 0.5) {
    sc.size_mm = size;
    if (auto spread = markers::spread_markers(p.mesh, "cone", sc)) return nearest_genome(p.sites, *spread);
  }
  ADD_FAILURE() << "no spread layout of " << g.size() << " markers fits the cone";
  return {};
}

TEST(Mgg, BeatsTheRandomAndTheSpreadLayoutsByMoreThanTheFastModelsError) {
  const testing::ConeProblem p(32);
  const MggConfig c = small_config();
  const MggState state = run(p, c, 2, c.n_loop);
  const Individual& best = Mgg::best(state);
  const Genome& g = best.genomes.at(0);
  auto scratch = p.model->make_scratch();
  // The GA maximises the fast model's count, which disagrees with the faithful
  // check (render and track) on 5.3% of the cone's viewpoints (README, `fabmark
  // eval placement`: 94.7% agreement on random layouts). A win within that,
  // 0.053 * 32 = 1.7 viewpoints, could be the search finding the model's mistakes
  // rather than a better layout, so the GA must win by at least ceil(1.7) = 2.
  const int views = static_cast<int>(p.views.size());
  const int margin = static_cast<int>(std::ceil((1 - 0.947) * views));
  const Fitness spread = p.model->evaluate(spread_baseline(p, g), {}, scratch);
  std::printf("GA %d valid (%zu markers); spread %d; random", best.fitness.valid, g.size(), spread.valid);
  // Random layouts: more than one, since one draw may be lucky or unlucky; the GA
  // must beat the best of them, as its own 16 random starting layouts are beaten
  // only by searching (elitism alone keeps the best start, it does not improve it).
  int random_best = 0;
  for (std::uint64_t k = 0; k < 16; ++k) {
    const Fitness r = p.model->evaluate(random_baseline(p.sites, g, c.gap_mm, k), {}, scratch);
    random_best = std::max(random_best, r.valid);
    std::printf(" %d", r.valid);
  }
  std::printf("; GA's best start %d\n", state.history.front().best.valid);
  EXPECT_GE(best.fitness.valid, spread.valid + margin);
  EXPECT_GE(best.fitness.valid, random_best + margin);
  EXPECT_GE(best.fitness.valid, state.history.front().best.valid + margin);
}

TEST(Mgg, IsTheSameForASeedWhateverTheThreadCount) {
  const testing::ConeProblem p(32);
  const MggState one = run(p, small_config(), 1, 15);
  const MggState two = run(p, small_config(), 2, 15);
  ASSERT_EQ(one.population.size(), two.population.size());
  for (std::size_t i = 0; i < one.population.size(); ++i) {
    EXPECT_EQ(one.population[i].genomes, two.population[i].genomes) << "individual " << i;
    EXPECT_EQ(one.population[i].fitness, two.population[i].fitness);
  }
  MggConfig other = small_config();
  other.seed = 43;
  const MggState different = run(p, other, 2, 15);
  EXPECT_NE(different.population[0].genomes, one.population[0].genomes);
}

TEST(Mgg, RejectsCountsOutsideTheRange) {
  const testing::ConeProblem p(8);
  MggConfig c = small_config();
  c.markers_start = 30;
  WorkerPool pool(1);
  Mgg mgg({{&p.sites, p.model.get()}}, c, pool);
  const auto state = mgg.initialise();
  ASSERT_FALSE(state);
  EXPECT_NE(std::string(state.status().c_str()).find("start 30"), std::string::npos);
}

}  // namespace
}  // namespace fabmark::placement

namespace fabmark::placement {
namespace {

TEST(Mgg, SeveralObjectsAreScoredTogetherAndAgainstEachOther) {
  const testing::ConeProblem a(24), b(24);
  MggConfig c = small_config();
  c.n_loop = 5;
  WorkerPool pool(2);
  Mgg mgg({{&a.sites, a.model.get()}, {&b.sites, b.model.get()}}, c, pool);
  auto state = mgg.initialise();
  ASSERT_TRUE(state) << state.status().c_str();
  for (int i = 0; i < c.n_loop; ++i) mgg.step(*state);
  auto sa = a.model->make_scratch();
  for (const auto& ind : state->population) {
    ASSERT_EQ(ind.genomes.size(), 2u);
    ASSERT_EQ(ind.per_object.size(), 2u);
    EXPECT_EQ(ind.fitness.valid, ind.per_object[0].valid + ind.per_object[1].valid);
    // Object A's share is its fast fitness with object B's markers as the rival layout.
    PointSet other = PointSet::of(b.sites, ind.genomes[1]);
    other.index(b.model->config().distance_tolerance_mm);
    EXPECT_EQ(a.model->evaluate(ind.genomes[0], std::span<const PointSet>(&other, 1), sa), ind.per_object[0]);
  }
  // An individual whose two layouts are the same markers is worth nothing.
  Individual twins;
  twins.genomes = {state->population[0].genomes[0], state->population[0].genomes[0]};
  mgg.evaluate(twins, 0);
  EXPECT_EQ(twins.fitness.valid, 0);
}

}  // namespace
}  // namespace fabmark::placement
