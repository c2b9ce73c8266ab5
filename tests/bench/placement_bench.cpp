// SPDX-License-Identifier: MIT
// One fitness evaluation of the genetic placement's fast model (paper section
// 3.2.2): the bunny, 240 viewpoints, a random 20-marker layout (the search's
// starting kind) and one of 25 (where it ends). `plain` is the rival search that
// tries every first pair, `indexed` the one that starts from the rarest distance:
// their ratio is the speed-up; 1e6 / time is evaluations per second per core.
#include <benchmark/benchmark.h>

#include <memory>

#include "app/markers/paper_objects.hpp"
#include "app/placement/fast_model.hpp"
#include "app/placement/rng.hpp"
#include "app/rig/virtual_world.hpp"
#include "platform/data_file.hpp"

namespace {

using namespace fabmark;

struct Problem {
  geometry::TriangleMesh mesh;
  placement::CandidateSites sites;
  std::vector<placement::Viewpoint> views;
  std::unique_ptr<placement::VisibilityTable> table;
  Problem() {
    const auto rig = rig::VirtualWorld::paper_default();
    mesh = *markers::make_paper_bunny(data_file("bunny.ply"));
    sites = *placement::make_candidate_sites(mesh, "bunny", {});
    views = placement::make_viewpoints(rig.ir, rig.working_centre_left, mesh.bounds().centre().cast<double>(), {});
    table =
        std::make_unique<placement::VisibilityTable>(mesh, sites, views, rig.ir, placement::DetectabilityConfig{}, 2);
  }
};

const Problem& problem() {
  static const Problem p;  // built once for all benchmarks of the binary
  return p;
}

void evaluate(benchmark::State& state, bool indexed) {
  const Problem& p = problem();
  placement::FastConfig config;
  config.pair_index = indexed;
  const placement::FastModel model(p.sites, *p.table, config);
  auto scratch = model.make_scratch();
  std::vector<placement::Genome> genomes;
  for (std::uint64_t i = 0; i < 16; ++i) {
    placement::Rng rng(1, 2, i);
    genomes.push_back(placement::random_genome(p.sites, static_cast<int>(state.range(0)), 2.0, rng));
  }
  std::size_t i = 0;
  int valid = 0;
  for (auto _ : state) {
    valid += model.evaluate(genomes[i++ % genomes.size()], {}, scratch).valid;
    benchmark::DoNotOptimize(valid);
  }
  state.counters["evaluations_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_FastEvaluatePlain(benchmark::State& state) { evaluate(state, false); }
void BM_FastEvaluateIndexed(benchmark::State& state) { evaluate(state, true); }

BENCHMARK(BM_FastEvaluatePlain)->Arg(20)->Arg(25)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FastEvaluateIndexed)->Arg(20)->Arg(25)->Unit(benchmark::kMicrosecond);

}  // namespace
