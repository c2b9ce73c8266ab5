// SPDX-License-Identifier: MIT
// Layout files (round trip, rejection naming the key) and evenly spread placement
// on the paper's objects.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "app/geometry/bvh.hpp"
#include "app/geometry/primitives.hpp"
#include "app/markers/layout_io.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
#include "platform/atomic_file.hpp"
#include "tests/unit/generated_section.hpp"

namespace fabmark::markers {
namespace {

MarkerLayout three_markers() {
  MarkerLayout l;
  l.mesh = "cone";
  for (int i = 0; i < 3; ++i) {
    MarkerPlacement m;
    m.centre = {10.0 * i, 5.0 * i * i, 1.0};
    m.size = 8 + i;
    l.markers.push_back(m);
  }
  l.compute_distances();
  return l;
}

TEST(LayoutFile, RoundTrips) {
  const MarkerLayout l = three_markers();
  auto text = encode_layout(l);
  ASSERT_TRUE(text.is_ok()) << text.status().c_str();
  auto back = parse_layout(*text, "mem.yaml");
  ASSERT_TRUE(back.is_ok()) << back.status().c_str();
  ASSERT_EQ(back->markers.size(), 3u);
  EXPECT_EQ(back->mesh, "cone");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((back->markers[i].centre - l.markers[i].centre).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(back->markers[i].size, l.markers[i].size);
  }
  EXPECT_NEAR(back->distances(0, 2), l.distances(0, 2), 1e-12);
}

TEST(LayoutFile, RejectionNamesFileAndKey) {
  auto text = encode_layout(three_markers());
  ASSERT_TRUE(text.is_ok());
  std::string bad = *text;
  bad.replace(bad.find("size: 9."), 8, "size: -1");
  auto r = parse_layout(bad, "bad.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(std::string(r.status().message()).find("bad.yaml: markers[1].size"), std::string::npos)
      << r.status().c_str();

  std::string no_mesh = *text;
  no_mesh.replace(no_mesh.find("mesh: cone"), 10, "meshx: cone");
  r = parse_layout(no_mesh, "m.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(std::string(r.status().message()).find("m.yaml: mesh"), std::string::npos) << r.status().c_str();

  r = parse_layout("not: [yaml", "broken.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(std::string(r.status().message()).find("broken.yaml"), std::string::npos);
}

TEST(LayoutFile, AnUnknownKeyIsRefusedWithTheNearestName) {
  auto text = encode_layout(three_markers());
  ASSERT_TRUE(text.is_ok());
  std::string typo = *text;
  typo.replace(typo.find("tangent"), 7, "tangnet");  // in markers[0]
  auto r = parse_layout(typo, "t.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_STREQ(r.status().c_str(), "t.yaml: markers[0]/tangnet: unknown key; did you mean 'tangent'?");
  std::string extra = *text;
  extra.replace(extra.find("units:"), 6, "unit:");
  r = parse_layout(extra, "u.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_STREQ(r.status().c_str(), "u.yaml: unit: unknown key; did you mean 'units'?");
}

// Two rings overlap when their centres are closer than the mean of their outer
// diameters (each ring reaches s/2 from its centre); a duplicated entry is the
// extreme case.
TEST(LayoutFile, OverlappingMarkersAreRefused) {
  MarkerLayout l = three_markers();
  l.markers[1].centre = l.markers[0].centre + Eigen::Vector3d(8.4, 0, 0);  // sizes 8 and 9: need 8.5 mm
  l.compute_distances();
  auto text = encode_layout(l);
  ASSERT_TRUE(text.is_ok());
  auto r = parse_layout(*text, "o.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_STREQ(r.status().c_str(),
               "o.yaml: markers[0] and markers[1] overlap: centres 8.4 mm apart, their rings need 8.5 mm");
  l.markers[1].centre = l.markers[0].centre + Eigen::Vector3d(8.6, 0, 0);
  l.compute_distances();
  text = encode_layout(l);
  ASSERT_TRUE(text.is_ok());
  EXPECT_TRUE(parse_layout(*text, "o.yaml").is_ok());
}

// app/markers/README.md's table between the markers is the schema's, byte for byte.
TEST(LayoutFile, TheReadmeTableIsTheSchemas) {
  testing::expect_generated_table("app/markers/README.md", "layout file", "app/markers/layout_io.cpp",
                                  layout_file_table());
}

TEST(LayoutFile, RejectsADistanceTableThatDisagreesWithTheCentres) {
  MarkerLayout l = three_markers();
  auto text = encode_layout(l);
  ASSERT_TRUE(text.is_ok());
  l.markers[2].centre.x() += 1;  // same table, moved marker
  auto moved = encode_layout(l);
  ASSERT_TRUE(moved.is_ok());
  std::string mixed = *moved;
  const auto table = text->substr(text->find("distances:"));
  mixed = mixed.substr(0, mixed.find("distances:")) + table;
  auto r = parse_layout(mixed, "mixed.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(std::string(r.status().message()).find("mixed.yaml: distances("), std::string::npos) << r.status().c_str();
}

// Found by fuzz_layout_reader: a distance table whose header claims more than its
// data made OpenCV allocate rows x cols (here 3 x 2^31) before reading it.
TEST(LayoutFile, ADistanceTableWhoseHeaderLiesIsRefusedBeforeOpenCvAllocatesIt) {
  auto text = encode_layout(three_markers());
  ASSERT_TRUE(text.is_ok());
  const std::string expect =
      "lie.yaml: distances: expected an opencv-matrix of 3 x 3 numbers (rows, cols, dt: d, data) for 3 markers";
  const auto at = text->find("cols: 3", text->find("distances:"));
  ASSERT_NE(at, std::string::npos);
  for (const char* cols : {"cols: 2147483647", "cols: YAML:3", "cols: 2"}) {
    std::string lie = *text;
    lie.replace(at, 7, cols);
    EXPECT_EQ(parse_layout(lie, "lie.yaml").status().message(), expect) << cols;
  }
}

// Found by fuzz_layout_reader: bytes on which OpenCV's YAML parser throws a
// std::length_error, not a cv::Exception; it used to end the process.
TEST(LayoutFile, AFileOpenCvsParserThrowsOnGetsAMessage) {
  auto bytes = read_file(FABMARK_TEST_DATA "/../fuzz/regressions/layout/opencv_parser_length_error");
  ASSERT_TRUE(bytes.is_ok()) << bytes.status().c_str();
  EXPECT_EQ(parse_layout(*bytes, "layout.yaml").status().message(),
            "layout.yaml: YAML the parser cannot read (basic_string::_M_create)");
}

double closest_pair(const MarkerLayout& l) {
  double d = 1e30;
  for (Eigen::Index i = 0; i < l.distances.rows(); ++i)
    for (Eigen::Index j = i + 1; j < l.distances.cols(); ++j) d = std::min(d, l.distances(i, j));
  return d;
}

TEST(Spread, SeventeenOnTheConeAreEvenAndOnTheSurface) {
  const auto cone = geometry::make_cone();
  auto l = spread_markers(cone, "cone", {});
  ASSERT_TRUE(l.is_ok()) << l.status().c_str();
  ASSERT_EQ(l->markers.size(), 17u);
  EXPECT_GT(closest_pair(*l), 25.0);  // mm: 17 markers over ~25,000 mm^2
  const geometry::Bvh bvh(cone);
  for (const auto& m : l->markers) {
    EXPECT_LT(bvh.closest_point(m.centre.cast<float>()).distance, 0.01);
    EXPECT_NEAR(m.tangent.dot(m.normal), 0, 1e-9);
  }
}

TEST(Spread, TwentyTwoOnThePaperBunny) {
  auto bunny = make_paper_bunny(std::string(FABMARK_TEST_DATA) + "/bunny.ply");
  ASSERT_TRUE(bunny.is_ok()) << bunny.status().c_str();
  const Eigen::Vector3f e = bunny->bounds().size();
  std::printf("paper bunny: %.1f x %.1f x %.1f mm\n", e.x(), e.y(), e.z());
  // Uniform scale: each extent within 4% of the paper's 127 x 99 x 126 mm.
  EXPECT_NEAR(e.x(), 127, 0.04 * 127);
  EXPECT_NEAR(e.y(), 99, 0.04 * 99);
  EXPECT_NEAR(e.z(), 126, 0.04 * 126);
  SpreadConfig c;
  c.markers = 22;
  auto l = spread_markers(*bunny, "bunny", c);
  ASSERT_TRUE(l.is_ok()) << l.status().c_str();
  EXPECT_EQ(l->markers.size(), 22u);
  EXPECT_GT(closest_pair(*l), 20.0);
}

TEST(MarkerLayout, CentroidIsTheMeanOfTheMarkerCentres) {
  MarkerLayout layout;
  layout.markers.resize(2);
  layout.markers[0].centre = Eigen::Vector3d(0, 0, 10);
  layout.markers[1].centre = Eigen::Vector3d(4, 2, 30);
  EXPECT_NEAR((layout.centroid() - Eigen::Vector3d(2, 1, 20)).norm(), 0, 1e-12);
  EXPECT_EQ(MarkerLayout{}.centroid(), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace fabmark::markers
