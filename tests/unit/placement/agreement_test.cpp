// SPDX-License-Identifier: MIT
// The fast validity model against the faithful one (render, track, compare with
// the truth) on a small case: random layouts on the cone.
#include <gtest/gtest.h>

#include <cstdio>
#include <span>
#include <vector>

#include "app/eval/faithful_validity.hpp"
#include "app/placement/rng.hpp"
#include "placement_fixture.hpp"

namespace fabmark::placement {
namespace {

TEST(FastVersusFaithful, AgreeOnRandomConeLayouts) {
  const testing::ConeProblem p(30);
  WorkerPool pool(2);
  int agree = 0, total = 0, faithful_valid = 0, tracked = 0;
  double translation_sum = 0;
  std::vector<markers::MarkerLayout> layouts;
  for (std::uint64_t l = 0; l < 2; ++l) {
    Rng rng(11, 0, l);
    const Genome g = random_genome(p.sites, 18, 2.0, rng);
    auto scratch = p.model->make_scratch();
    std::vector<Verdict> verdicts(p.views.size());
    (void)p.model->evaluate(g, {}, scratch, verdicts);
    layouts.push_back(to_layout(p.sites, g, "cone"));
    const auto judged = eval::judge_faithfully(p.rig, p.mesh, layouts.back(), p.views, eval::FaithfulConfig{}, pool);
    for (std::size_t v = 0; v < p.views.size(); ++v, ++total) {
      agree += (verdicts[v] == Verdict::valid) == judged[v].valid ? 1 : 0;
      faithful_valid += judged[v].valid ? 1 : 0;
      tracked += judged[v].status == registration::PoseStatus::ok ? 1 : 0;
      if (judged[v].valid) {
        // A valid viewpoint is one the tracker answered, from at least the three
        // markers seen by both cameras that fix a rigid pose.
        EXPECT_EQ(judged[v].status, registration::PoseStatus::ok) << "viewpoint " << v;
        EXPECT_GE(judged[v].visible_both, 3) << "viewpoint " << v;
        translation_sum += judged[v].translation_error_mm;
      }
    }
  }
  // The valid poses are not merely under the 2 mm cut that defines them: on
  // average they meet the paper's pose target, 0.5 mm (issue 16; the tracker's
  // mean marker error on the cone is 0.11-0.13 mm, `fabmark eval pose --objects
  // cone --quick`, and this case measures 0.067 mm at the object's centre), so a
  // tracker that drifted towards the cut would fail here while the verdicts still
  // agreed.
  ASSERT_GT(faithful_valid, 0);
  const double mean_translation = translation_sum / faithful_valid;
  std::printf("agreement %d of %d, faithful valid %d, tracked %d, mean translation error %.3f mm\n", agree, total,
              faithful_valid, tracked, mean_translation);
  EXPECT_LE(mean_translation, 0.5);
  // Another object with the same markers: its tracker claims a pose wherever this
  // one does, so no viewpoint may stay valid and every tracked one is confused.
  const auto twin = eval::judge_faithfully(p.rig, p.mesh, layouts[0], p.views, eval::FaithfulConfig{}, pool,
                                           std::span<const markers::MarkerLayout>(&layouts[0], 1));
  int twin_tracked = 0;
  for (std::size_t v = 0; v < twin.size(); ++v) {
    EXPECT_FALSE(twin[v].valid) << "viewpoint " << v;
    EXPECT_EQ(twin[v].confused, twin[v].status == registration::PoseStatus::ok) << "viewpoint " << v;
    twin_tracked += twin[v].status == registration::PoseStatus::ok ? 1 : 0;
  }
  EXPECT_GT(twin_tracked, 0);  // else the rule had nothing to act on
  // Both kinds of viewpoint occur, so agreement is not just "all valid".
  EXPECT_GT(faithful_valid, total / 3);
  EXPECT_LT(faithful_valid, total);
  // `fabmark eval placement` measures about 94% on the cone; the small case must not fall far below.
  EXPECT_GE(static_cast<double>(agree) / total, 0.85) << agree << " of " << total;
}

}  // namespace
}  // namespace fabmark::placement
