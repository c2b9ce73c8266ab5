// SPDX-License-Identifier: MIT
#include "app/placement/mgg.hpp"

#include <algorithm>
#include <numeric>

namespace fabmark::placement {
namespace {

constexpr std::uint64_t kParentStream = ~std::uint64_t{0};
constexpr std::uint64_t kInitStream = ~std::uint64_t{1};

Eigen::Vector3d random_direction(Rng& rng) {
  const double z = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * std::numbers::pi);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

Mgg::Mgg(std::vector<ObjectSpace> objects, const MggConfig& config, WorkerPool& pool)
    : objects_(std::move(objects)), config_(config), pool_(pool) {
  scratch_.resize(static_cast<std::size_t>(pool_.threads()));
  for (auto& per_thread : scratch_)
    for (const auto& o : objects_) per_thread.push_back(o.model->make_scratch());
}

Status Mgg::check() const {
  const MggConfig& c = config_;
  if (objects_.empty()) return Status::error(ErrorCode::invalid_argument, "placement: no object to place");
  if (c.n_seed < 2 || c.n_family < 1 || c.n_loop < 0) {
    return Status::error(ErrorCode::invalid_argument,
                         "placement: N_seed %d, N_family %d, N_loop %d: need N_seed >= 2, N_family >= 1, N_loop >= 0",
                         c.n_seed, c.n_family, c.n_loop);
  }
  if (c.markers_min < 3 || c.markers_max < c.markers_min || c.markers_start < c.markers_min ||
      c.markers_start > c.markers_max || c.markers_max > FastModel::kMaxMarkers) {
    return Status::error(ErrorCode::invalid_argument,
                         "placement: marker counts min %d, start %d, max %d: need 3 <= min <= start <= max <= %d",
                         c.markers_min, c.markers_start, c.markers_max, FastModel::kMaxMarkers);
  }
  return Status::ok();
}

Individual Mgg::random_individual(Rng& rng) const {
  Individual ind;
  for (const auto& o : objects_)
    ind.genomes.push_back(random_genome(*o.sites, config_.markers_start, config_.gap_mm, rng));
  return ind;
}

void Mgg::repair(Genome& g, const CandidateSites& sites, Rng& rng) const {
  Genome kept;
  kept.reserve(g.size());
  for (const Gene& gene : g)
    if (fits(kept, sites, gene, kept.size(), config_.gap_mm)) kept.push_back(gene);
  g.swap(kept);
  while (static_cast<int>(g.size()) > config_.markers_max)
    g.erase(g.begin() + rng.below(static_cast<std::uint32_t>(g.size())));
  while (static_cast<int>(g.size()) < config_.markers_min && add_random_gene(g, sites, config_.gap_mm, rng)) {
  }
}

void Mgg::crossover(const Genome& a, const Genome& b, const CandidateSites& sites, Rng& rng, Genome& first,
                    Genome& second) const {
  const Eigen::Vector3d u = random_direction(rng);
  // The plane passes through a random marker of either parent, so it cuts the
  // markers' spread rather than missing it.
  const Genome& pick = rng.chance(0.5) || b.empty() ? a : b;
  const double h =
      pick.empty() ? 0
                   : u.dot(sites.sites[pick[rng.below(static_cast<std::uint32_t>(pick.size()))].site].marker.centre);
  first.clear();
  second.clear();
  for (const Gene& g : a) (u.dot(sites.sites[g.site].marker.centre) >= h ? first : second).push_back(g);
  for (const Gene& g : b) (u.dot(sites.sites[g.site].marker.centre) >= h ? second : first).push_back(g);
}

void Mgg::mutate(Genome& g, const CandidateSites& sites, Rng& rng) const {
  const double p = g.empty() ? 0 : 1.0 / static_cast<double>(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!rng.chance(p)) continue;
    Gene changed = g[i];
    if (rng.chance(config_.move_share)) {
      changed.site = sites.neighbours_of(changed.site)[rng.below(static_cast<std::uint32_t>(sites.neighbour_count))];
    } else {
      changed.size_mm = static_cast<float>(changed.size_mm + config_.size_step_mm * rng.normal());
    }
    changed.size_mm = static_cast<float>(
        std::clamp(static_cast<double>(changed.size_mm), sites.size_min_mm, sites.sites[changed.site].max_size_mm));
    if (fits(g, sites, changed, i, config_.gap_mm)) g[i] = changed;
  }
  if (static_cast<int>(g.size()) < config_.markers_max && rng.chance(config_.add_probability))
    add_random_gene(g, sites, config_.gap_mm, rng);
  if (static_cast<int>(g.size()) > config_.markers_min && rng.chance(config_.remove_probability))
    g.erase(g.begin() + rng.below(static_cast<std::uint32_t>(g.size())));
}

void Mgg::evaluate(Individual& ind, int thread) {
  auto& scratch = scratch_[static_cast<std::size_t>(thread)];
  std::vector<PointSet> sets;
  if (objects_.size() > 1)
    for (std::size_t o = 0; o < objects_.size(); ++o) {
      sets.push_back(PointSet::of(*objects_[o].sites, ind.genomes[o]));
      sets.back().index(objects_[o].model->config().distance_tolerance_mm);
    }
  ind.per_object.assign(objects_.size(), {});
  ind.fitness = {};
  std::vector<PointSet> others;
  for (std::size_t o = 0; o < objects_.size(); ++o) {
    others.clear();
    for (std::size_t p = 0; p < sets.size(); ++p)
      if (p != o) others.push_back(sets[p]);
    ind.per_object[o] = objects_[o].model->evaluate(ind.genomes[o], others, scratch[o]);
    ind.fitness.valid += ind.per_object[o].valid;
    ind.fitness.robust += ind.per_object[o].robust;
  }
}

HistoryPoint Mgg::summarise(const std::vector<Individual>& population) {
  HistoryPoint h;
  double sum = 0;
  for (const auto& ind : population) {
    h.best = std::max(h.best, ind.fitness);
    sum += ind.fitness.valid;
  }
  h.mean_valid = population.empty() ? 0 : sum / static_cast<double>(population.size());
  return h;
}

Result<MggState> Mgg::initialise() {
  if (Status s = check(); !s) return s;
  MggState state;
  state.population.resize(static_cast<std::size_t>(config_.n_seed));
  pool_.run(state.population.size(), [&](std::size_t i, int thread) {
    Rng rng(config_.seed, kInitStream, i);
    state.population[i] = random_individual(rng);
    evaluate(state.population[i], thread);
  });
  for (std::size_t o = 0; o < objects_.size(); ++o) {
    const auto& g = state.population.front().genomes[o];
    if (static_cast<int>(g.size()) < config_.markers_min) {
      return Status::error(ErrorCode::invalid_argument,
                           "placement: object %zu fits only %zu non-overlapping markers of %.1f mm or more; the "
                           "minimum is %d (lower --markers-min or --size-min)",
                           o + 1, g.size(), objects_[o].sites->size_min_mm, config_.markers_min);
    }
  }
  state.evaluations = config_.n_seed;
  state.history.push_back(summarise(state.population));
  return state;
}

void Mgg::step(MggState& state) {
  const auto loop = static_cast<std::uint64_t>(state.loops_done);
  Rng pick(config_.seed, loop, kParentStream);
  const auto n = static_cast<std::uint32_t>(state.population.size());
  const std::uint32_t i = pick.below(n);
  std::uint32_t j = pick.below(n - 1);
  if (j >= i) ++j;
  const Individual& pa = state.population[i];
  const Individual& pb = state.population[j];
  children_.resize(2 * static_cast<std::size_t>(config_.n_family));
  pool_.run(static_cast<std::size_t>(config_.n_family), [&](std::size_t f, int thread) {
    Rng rng(config_.seed, loop, f);
    Individual& c1 = children_[2 * f];
    Individual& c2 = children_[2 * f + 1];
    c1.genomes.resize(objects_.size());
    c2.genomes.resize(objects_.size());
    for (std::size_t o = 0; o < objects_.size(); ++o) {
      const CandidateSites& sites = *objects_[o].sites;
      crossover(pa.genomes[o], pb.genomes[o], sites, rng, c1.genomes[o], c2.genomes[o]);
      mutate(c1.genomes[o], sites, rng);
      mutate(c2.genomes[o], sites, rng);
      repair(c1.genomes[o], sites, rng);
      repair(c2.genomes[o], sites, rng);
    }
    evaluate(c1, thread);
    evaluate(c2, thread);
  });
  // The best two of family and parents: children come first in this order, so
  // among equals a child wins, then the earlier one.
  const std::size_t size = children_.size() + 2;
  auto member = [&](std::size_t k) -> const Individual& {
    return k < children_.size() ? children_[k] : (k == children_.size() ? pa : pb);
  };
  std::vector<std::size_t> order(size);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::partial_sort(order.begin(), order.begin() + 2, order.end(), [&](std::size_t a, std::size_t b) {
    const Fitness& fa = member(a).fitness;
    const Fitness& fb = member(b).fitness;
    return fa != fb ? fa > fb : a < b;
  });
  Individual first = member(order[0]), second = member(order[1]);
  state.population[i] = std::move(first);
  state.population[j] = std::move(second);
  state.evaluations += 2LL * config_.n_family;
  ++state.loops_done;
  state.history.push_back(summarise(state.population));
}

const Individual& Mgg::best(const MggState& state) {
  return *std::max_element(state.population.begin(), state.population.end(),
                           [](const Individual& a, const Individual& b) { return a.fitness < b.fitness; });
}

}  // namespace fabmark::placement
