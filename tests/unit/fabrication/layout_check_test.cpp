// SPDX-License-Identifier: MIT
// Bad layouts are refused with a message that names the marker; printable ones
// pass, with warnings where a marker is finer than the printer or on a surface
// too curved for it.
#include <gtest/gtest.h>

#include <string>

#include "app/fabrication/layout_check.hpp"
#include "app/geometry/bvh.hpp"
#include "app/geometry/primitives.hpp"
#include "tests/unit/fabrication/fabrication_fixture.hpp"

namespace fabmark::fabrication {
namespace {

const markers::MarkerLayout& layout() {
  static const markers::MarkerLayout l = testing::cone_layout(12);
  return l;
}

std::string refusal(const markers::MarkerLayout& l, const ExportOptions& o = {}) {
  const auto r = check_layout(geometry::make_cone(), l, o, "bad.yaml");
  return r.is_ok() ? std::string("accepted") : std::string(r.status().message());
}

TEST(LayoutCheck, AcceptsAGoodLayoutAndMeasuresItsCurvature) {
  ASSERT_EQ(layout().markers.size(), 6u);
  const auto r = check_layout(geometry::make_cone(), layout(), {}, "cone.yaml");
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  // The gap between checker and ring: 0.1 s.
  EXPECT_NEAR(r->smallest_feature_mm, 1.2, 1e-9);
  for (std::size_t m = 0; m < r->markers.size(); ++m) {
    const auto& c = r->markers[m];
    const auto& mk = layout().markers[m];
    // Off the faceted cone (96 sides) by at most its sagitta, r (1 - cos(pi / 96)) < 0.03 mm.
    EXPECT_LT(c.surface_distance_mm, 0.03);
    // The side bends away across the cone by 0.894 d^2 / (2 r) at distance d: at the
    // disk's edge (d = s / 2). Tolerance: the samples reach d to within their
    // spacing (16 per mm^2: 0.25 mm, 8% of d^2) and the facets add 0.03 mm.
    const double radius = std::hypot(mk.centre.x(), mk.centre.y());
    const double expected = 0.894 * 36 / (2 * radius);
    EXPECT_NEAR(c.plane_deviation_mm, expected, 0.08 * expected + 0.03) << "marker " << m;
  }
  // 12 mm markers low on the cone's side at 600 dpi: nothing to warn about.
  EXPECT_TRUE(r->warnings.empty()) << r->warnings.front().text;
}

TEST(LayoutCheck, RefusesAMarkerOffTheSurfaceNamingIt) {
  auto l = layout();
  l.markers[2].centre += 2.0 * l.markers[2].normal;
  const std::string msg = refusal(l);
  EXPECT_NE(msg.find("bad.yaml: markers[2].centre"), std::string::npos) << msg;
  EXPECT_NE(msg.find("off the surface"), std::string::npos) << msg;
}

TEST(LayoutCheck, RefusesAMarkerFacingIntoTheObject) {
  auto l = layout();
  l.markers[4].normal = -l.markers[4].normal;
  const std::string msg = refusal(l);
  EXPECT_NE(msg.find("markers[4].normal"), std::string::npos) << msg;
}

TEST(LayoutCheck, RefusesSizesOutOfRangeNamingTheMarker) {
  auto l = layout();
  l.markers[1].size = 0.5;
  std::string msg = refusal(l);
  EXPECT_NE(msg.find("markers[1].size = 0.5 mm: expected 2 to 100 mm"), std::string::npos) << msg;
  l = layout();
  l.markers[3].size = 250;
  msg = refusal(l);
  EXPECT_NE(msg.find("markers[3].size"), std::string::npos) << msg;
}

TEST(LayoutCheck, RefusesOverlappingMarkersNamingBoth) {
  auto l = layout();
  // Marker 5 moved onto marker 0's surface point, 4 mm along its tangent: the rings
  // (6 mm radius each) overlap.
  l.markers[5] = l.markers[0];
  const auto cone = geometry::make_cone();
  const geometry::Bvh bvh(cone);
  const Eigen::Vector3d moved = l.markers[0].centre + 4.0 * l.markers[0].tangent;
  l.markers[5].centre = bvh.closest_point(moved.cast<float>()).point.cast<double>();  // back onto the faceted side
  const std::string msg = refusal(l);
  EXPECT_NE(msg.find("markers[0] and markers[5] overlap"), std::string::npos) << msg;
}

TEST(LayoutCheck, WarnsWhereAMarkerIsFinerThanTheFdmLine) {
  auto l = layout();
  l.markers[2].size = 3;  // a 0.3 mm gap against a 0.4 mm line
  ExportOptions o;
  o.printer = Printer::dual_fdm;
  o.appearance = markers::Appearance::covering;
  const auto r = check_layout(geometry::make_cone(), l, o, "small.yaml");
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  ASSERT_FALSE(r->warnings.empty());
  EXPECT_EQ(r->warnings.front().marker, 2);
  EXPECT_NE(r->warnings.front().text.find("under two printer dots"), std::string::npos);
}

TEST(LayoutCheck, WarnsWhereTheSurfaceIsTooCurvedForTheMarker) {
  // A 30 mm marker on a 20 mm ball: its plane leaves the surface by far more than 5% of 30 mm.
  const auto ball = geometry::make_ball(20, 96, 48);
  markers::MarkerLayout l;
  l.mesh = "ball";
  markers::MarkerPlacement m;
  m.centre = geometry::Bvh(ball).closest_point({20, 0, 0}).point.cast<double>();
  m.normal = {1, 0, 0};
  m.tangent = {0, 0, 1};
  m.size = 30;
  l.markers.push_back(m);
  l.compute_distances();
  const auto r = check_layout(ball, l, {}, "ball.yaml");
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  bool curved = false;
  for (const auto& w : r->warnings) curved |= w.marker == 0 && w.text.find("too curved") != std::string::npos;
  EXPECT_TRUE(curved);
  // The sagitta of a 15 mm radius disk on a 20 mm sphere: 20 - sqrt(20^2 - 15^2) = 6.77 mm,
  // less what the faceting and the printed-side limit (0.25 s = 7.5 mm) cut off.
  EXPECT_GT(r->markers[0].plane_deviation_mm, 5.0);
}

}  // namespace
}  // namespace fabmark::fabrication
