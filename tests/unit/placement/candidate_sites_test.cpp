// SPDX-License-Identifier: MIT
#include "app/placement/candidate_sites.hpp"

#include <gtest/gtest.h>

#include "app/geometry/primitives.hpp"

namespace fabmark::placement {
namespace {

TEST(CandidateSites, AreFlatEnoughAndSizedWithinTheRange) {
  const auto cone = geometry::make_cone();
  SiteConfig config;
  config.samples = 12000;
  config.stride = 4;
  const auto sites = make_candidate_sites(cone, "cone", config);
  ASSERT_TRUE(sites) << sites.status().c_str();
  ASSERT_GT(sites->sites.size(), 500u);
  const double slope_normal_z = 1 / std::sqrt(5.0);  // the cone's side: radius 50 over height 100
  int on_base = 0;
  for (const auto& s : sites->sites) {
    EXPECT_GE(s.max_size_mm, config.size_min_mm);
    EXPECT_LE(s.max_size_mm, config.size_max_mm);
    on_base += s.marker.normal.z() < -0.9 ? 1 : 0;
    // On the side, the marker's normal is the cone's (to 0.02: facets).
    if (s.marker.centre.z() > 1) {
      EXPECT_NEAR(s.marker.normal.z(), slope_normal_z, 0.02);
    }
    // Near the apex the side curves too fast for big markers: the largest size
    // fits only where the radius is large enough.
    const double radius = 50 * (1 - s.marker.centre.z() / 100);
    if (s.max_size_mm >= 14) {
      EXPECT_GT(radius, 10);
    }
  }
  EXPECT_EQ(on_base, 0);  // the underside is excluded
  // Neighbours: distinct, not the site itself, nearest first.
  for (std::size_t i = 0; i < 20; ++i) {
    const auto* n = sites->neighbours_of(i);
    double last = 0;
    for (int k = 0; k < sites->neighbour_count; ++k) {
      EXPECT_NE(n[k], i);
      const double d = (sites->sites[n[k]].marker.centre - sites->sites[i].marker.centre).norm();
      EXPECT_GE(d, last);
      last = d;
    }
  }
}

TEST(CandidateSites, RejectABadSizeRange) {
  SiteConfig config;
  config.size_min_mm = 12;
  config.size_max_mm = 8;
  const auto sites = make_candidate_sites(geometry::make_cone(), "cone", config);
  ASSERT_FALSE(sites);
  EXPECT_NE(std::string(sites.status().c_str()).find("not a range"), std::string::npos);
}

}  // namespace
}  // namespace fabmark::placement
