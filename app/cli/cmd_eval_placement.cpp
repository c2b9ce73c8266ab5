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
#include <string>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/placement_setup.hpp"
#include "app/placement/rng.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval placement [--object cone,bunny] [--layouts N (6)] [--markers N (20)] [--json]\n%s",
               placement_option_help());
  return 2;
}

struct Agreement {
  std::string object;
  int both_valid = 0, both_invalid = 0, fast_only = 0, faithful_only = 0;
  std::map<std::string, int> fast_reasons;      // faithful valid, fast not: the fast verdict
  std::map<std::string, int> faithful_reasons;  // fast valid, faithful not: the tracker's outcome
  [[nodiscard]] int total() const { return both_valid + both_invalid + fast_only + faithful_only; }
  [[nodiscard]] double rate() const { return total() ? static_cast<double>(both_valid + both_invalid) / total() : 0; }
};

}  // namespace

int cmd_eval_placement(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json"});
  if (!args || !args->positional().empty()) return usage();
  std::set<std::string> known = placement_option_names();
  known.insert({"layouts", "markers", "json"});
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
    for (long long l = 0; l < *layouts; ++l) {
      placement::Rng rng(options->mgg.seed, 0xa9ee, static_cast<std::uint64_t>(l));
      const placement::Genome g =
          placement::random_genome(o.sites, static_cast<int>(*count), options->mgg.gap_mm, rng);
      std::vector<placement::Verdict> verdicts(o.views.size());
      (void)o.model->evaluate(g, {}, scratch, verdicts);
      const auto faithful = placement::judge_faithfully(options->rig, o.mesh, placement::to_layout(o.sites, g, name),
                                                        o.views, options->faithful, pool);
      for (std::size_t v = 0; v < o.views.size(); ++v) {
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
  }
  if (args->has("json")) {
    std::printf("{\"cases\": [");
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& a = results[i];
      std::printf("%s\n  {\"object\": \"%s\", \"viewpoints\": %d, \"agreement\": %.4f, \"both_valid\": %d, "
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
      for (const auto& [why, n] : a.fast_reasons) std::printf("    faithful valid, fast says %s: %d\n", why.c_str(), n);
      for (const auto& [why, n] : a.faithful_reasons)
        std::printf("    fast valid, tracker: %s: %d\n", why.c_str(), n);
    }
  }
  return 0;
}

}  // namespace fabmark::cli
