// SPDX-License-Identifier: MIT
#include "app/placement/fast_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "app/eval/faithful_validity.hpp"
#include "app/placement/rng.hpp"
#include "placement_fixture.hpp"

namespace fabmark::placement {
namespace {

// Three rings of six markers on the cone's side at the same angles: turning the
// cone by 60 degrees maps the layout onto itself, so every set of visible markers
// has a second, equally good assignment (paper section 3.2.2: the placement must
// make the pose unique; this one cannot).
CandidateSites symmetric_cone_sites() {
  CandidateSites s;
  s.size_min_mm = 8;
  s.size_max_mm = 14;
  for (double h : {15.0, 40.0, 65.0})
    for (int k = 0; k < 6; ++k) {
      const double phi = k * std::numbers::pi / 3 + 0.1;
      const double r = 50 * (1 - h / 100);
      CandidateSite site;
      site.marker.centre = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), h);
      site.marker.normal = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.5).normalized();
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
      site.marker.tangent = (up - up.dot(site.marker.normal) * site.marker.normal).normalized();
      site.marker.size = 10;
      site.max_size_mm = 10;
      s.sites.push_back(site);
    }
  return s;
}

TEST(FastModel, ASymmetricLayoutScoresLowAndARandomOneDoesNot) {
  const CandidateSites symmetric_sites = symmetric_cone_sites();
  const testing::ConeProblem symmetric(48, &symmetric_sites);
  Genome all;
  for (std::uint32_t i = 0; i < symmetric_sites.sites.size(); ++i) all.push_back({i, 10.0f});
  auto scratch = symmetric.model->make_scratch();
  std::vector<Verdict> verdicts(symmetric.views.size());
  std::vector<int> visible(symmetric.views.size());
  const Fitness sym = symmetric.model->evaluate(all, {}, scratch, verdicts, visible);
  int enough = 0, ambiguous = 0, collinear = 0;
  for (std::size_t v = 0; v < verdicts.size(); ++v) {
    enough += visible[v] >= 3 ? 1 : 0;
    ambiguous += verdicts[v] == Verdict::ambiguous ? 1 : 0;
    collinear += verdicts[v] == Verdict::degenerate ? 1 : 0;  // one marker per ring, on one line of the cone
  }
  EXPECT_GT(enough, 30);                         // the markers are seen...
  EXPECT_GT(ambiguous, enough / 2);              // ...and their pattern repeats every 60 degrees,
  EXPECT_GE(ambiguous + collinear, enough - 2);  // or they lie on one line
  EXPECT_LE(sym.valid, 2);

  // The same count at random sites of the real cone is valid from most viewpoints.
  const testing::ConeProblem cone(48);
  Rng rng(5);
  const Genome random = random_genome(cone.sites, 18, 2.0, rng);
  ASSERT_EQ(random.size(), 18u);
  auto cone_scratch = cone.model->make_scratch();
  const Fitness rnd = cone.model->evaluate(random, {}, cone_scratch);
  EXPECT_GT(rnd.valid, 30);

  // The tracker agrees: rendered and registered, the symmetric cone is never
  // given a pose within the thresholds.
  WorkerPool pool(2);
  const std::vector<Viewpoint> some(symmetric.views.begin(), symmetric.views.begin() + 10);
  const auto judged = eval::judge_faithfully(symmetric.rig, symmetric.mesh, to_layout(symmetric_sites, all, "cone"),
                                             some, eval::FaithfulConfig{}, pool);
  int valid = 0;
  for (const auto& r : judged) valid += r.valid ? 1 : 0;
  EXPECT_LE(valid, 1);
}

TEST(FastModel, CountsTooFewWhenFewerThanThreeMarkersAreSeen) {
  const testing::ConeProblem cone(48);
  Rng rng(9);
  const Genome two = random_genome(cone.sites, 2, 2.0, rng);
  auto scratch = cone.model->make_scratch();
  std::vector<Verdict> verdicts(cone.views.size());
  EXPECT_EQ(cone.model->evaluate(two, {}, scratch, verdicts).valid, 0);
  for (const Verdict v : verdicts) EXPECT_EQ(v, Verdict::too_few);
}

TEST(FastModel, AnotherObjectWithTheSameMarkersMakesEveryViewpointConfusable) {
  const testing::ConeProblem cone(48);
  Rng rng(3);
  const Genome g = random_genome(cone.sites, 18, 2.0, rng);
  auto scratch = cone.model->make_scratch();
  const Fitness alone = cone.model->evaluate(g, {}, scratch);
  ASSERT_GT(alone.valid, 20);
  // A second object carrying an exact copy of the layout (moved: distances do not care).
  std::vector<Eigen::Vector3d> copy;
  for (const auto& gene : g) copy.push_back(cone.sites.sites[gene.site].marker.centre + Eigen::Vector3d(300, 0, 0));
  const PointSet twin = PointSet::of(copy);
  std::vector<Verdict> verdicts(cone.views.size());
  const Fitness with_twin = cone.model->evaluate(g, std::span<const PointSet>(&twin, 1), scratch, verdicts);
  EXPECT_EQ(with_twin.valid, 0);
  int confusable = 0;
  for (const Verdict v : verdicts) confusable += v == Verdict::confusable ? 1 : 0;
  EXPECT_GE(confusable, alone.valid);
}

}  // namespace
}  // namespace fabmark::placement

namespace fabmark::placement {
namespace {

TEST(FastModel, TheIndexedRivalSearchGivesThePlainSearchsVerdicts) {
  const testing::ConeProblem cone(64);
  FastConfig plain_config;
  plain_config.pair_index = false;
  const FastModel plain(cone.sites, *cone.table, plain_config);
  auto s1 = cone.model->make_scratch();
  auto s2 = plain.make_scratch();
  int compared = 0, ambiguous = 0;
  for (std::uint64_t l = 0; l < 12; ++l) {
    Rng rng(21, 1, l);
    // Crowded layouts have more coincidental distances, so both searches have work.
    const Genome g = random_genome(cone.sites, 10 + static_cast<int>(l) * 3, 1.0, rng);
    std::vector<Verdict> a(cone.views.size()), b(cone.views.size());
    EXPECT_EQ(cone.model->evaluate(g, {}, s1, a), plain.evaluate(g, {}, s2, b));
    for (std::size_t v = 0; v < a.size(); ++v, ++compared) {
      EXPECT_EQ(a[v], b[v]) << "layout " << l << " viewpoint " << v;
      ambiguous += a[v] == Verdict::ambiguous ? 1 : 0;
    }
  }
  EXPECT_EQ(compared, 12 * 64);
  EXPECT_GT(ambiguous, 0);  // the comparison covered ambiguous viewpoints too
}

}  // namespace
}  // namespace fabmark::placement
