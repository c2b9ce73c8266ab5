// SPDX-License-Identifier: MIT
// The fast validity model against the faithful one (render, track, compare with
// the truth) on a small case: random layouts on the cone.
#include <gtest/gtest.h>

#include "app/placement/faithful_validity.hpp"
#include "app/placement/rng.hpp"
#include "placement_fixture.hpp"

namespace fabmark::placement {
namespace {

TEST(FastVersusFaithful, AgreeOnRandomConeLayouts) {
  const testing::ConeProblem p(30);
  WorkerPool pool(2);
  int agree = 0, total = 0, faithful_valid = 0;
  for (std::uint64_t l = 0; l < 2; ++l) {
    Rng rng(11, 0, l);
    const Genome g = random_genome(p.sites, 18, 2.0, rng);
    auto scratch = p.model->make_scratch();
    std::vector<Verdict> verdicts(p.views.size());
    (void)p.model->evaluate(g, {}, scratch, verdicts);
    const auto judged = judge_faithfully(p.rig, p.mesh, to_layout(p.sites, g, "cone"), p.views, FaithfulConfig{}, pool);
    for (std::size_t v = 0; v < p.views.size(); ++v, ++total) {
      agree += (verdicts[v] == Verdict::valid) == judged[v].valid ? 1 : 0;
      faithful_valid += judged[v].valid ? 1 : 0;
      if (judged[v].valid) {
        EXPECT_LE(judged[v].rotation_error_rad, 0.01745);
        EXPECT_LE(judged[v].translation_error_mm, 2.0);
      }
    }
  }
  // Both kinds of viewpoint occur, so agreement is not just "all valid".
  EXPECT_GT(faithful_valid, total / 3);
  EXPECT_LT(faithful_valid, total);
  // `fabmark eval placement` measures about 94% on the cone; the small case must not fall far below.
  EXPECT_GE(static_cast<double>(agree) / total, 0.85) << agree << " of " << total;
}

}  // namespace
}  // namespace fabmark::placement
