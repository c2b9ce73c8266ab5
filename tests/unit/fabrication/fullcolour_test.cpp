// SPDX-License-Identifier: MIT
// Full-colour export of the paper's cone, re-imported through the project's mesh
// readers: every marker's printed centre (the centroid of its darkness, which is
// the centre because the marker is point-symmetric: ring, and checker quadrants I
// and III) lands on the layout's centre, no ink falls outside the markers, and
// the atlas charts cannot bleed into each other at the mipmap levels the gutter
// promises.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <vector>

#include "app/fabrication/exporter.hpp"
#include "app/fabrication/marker_paint.hpp"
#include "app/fabrication/refine.hpp"
#include "app/fabrication/texture_atlas.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "tests/unit/fabrication/fabrication_fixture.hpp"
#include "tests/unit/fabrication/ink_measure.hpp"

namespace fabmark::fabrication {
namespace {

class FullColourExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new testing::ScratchDir("fabmark_fullcolour_");
    layout_ = new markers::MarkerLayout(testing::cone_layout(12));
    ExportRequest rq;
    rq.mesh = geometry::make_cone();
    rq.object = "cone";
    rq.layout = *layout_;
    rq.layout_name = "cone.yaml";
    rq.out_dir = scratch_->dir();
    auto r = export_print(rq);
    status_ = new Status(r.is_ok() ? Status::ok() : r.status());
    if (r.is_ok()) report_ = new PrintReport(*r);
  }
  static void TearDownTestSuite() {
    delete report_;
    delete status_;
    delete layout_;
    delete scratch_;
  }
  void SetUp() override { ASSERT_TRUE(status_->is_ok()) << status_->c_str(); }

  static testing::ScratchDir* scratch_;
  static markers::MarkerLayout* layout_;
  static Status* status_;
  static PrintReport* report_;
};
testing::ScratchDir* FullColourExport::scratch_ = nullptr;
markers::MarkerLayout* FullColourExport::layout_ = nullptr;
Status* FullColourExport::status_ = nullptr;
PrintReport* FullColourExport::report_ = nullptr;

TEST_F(FullColourExport, ObjAtlasPutsEveryMarkerCentreWithinOneTexel) {
  auto mesh = geometry::read_mesh(scratch_->path("cone_textured.obj"));
  ASSERT_TRUE(mesh.is_ok()) << mesh.status().c_str();
  ASSERT_EQ(mesh->corner_uvs.size(), mesh->triangles.size());
  EXPECT_TRUE(mesh->is_watertight());
  auto atlas = image::read_image(scratch_->path("cone_atlas.png"));
  ASSERT_TRUE(atlas.is_ok()) << atlas.status().c_str();
  const ExportOptions o;
  const double texel = o.texel_mm();
  const testing::InkCentroids ink = testing::atlas_ink(*mesh, *atlas, *layout_, o);
  for (std::size_t m = 0; m < layout_->markers.size(); ++m) {
    const auto& mk = layout_->markers[m];
    ASSERT_GT(ink.mass[m], 0) << "marker " << m << " has no ink";
    // The dark area of a marker: ring + two checker quadrants = pi s^2 (0.5^2 - 0.38^2 + 0.28^2 / 2).
    const double dark_area = M_PI * mk.size * mk.size * (0.25 - 0.1444 + 0.0392);
    // The print covers more surface than the plane pattern by 1 / cos of the side's
    // tilt from the marker plane: at most 0.894 * 6 / 30 = 0.18 rad at the ring's
    // edge (r >= 30 mm here), 1.6%.
    EXPECT_NEAR(ink.mass[m], dark_area, 0.02 * dark_area) << "marker " << m;
    // Half an atlas texel at 600 dpi (0.021 mm): a chart snapped to the texel grid
    // would be off by up to that; ours is placed exactly, so the bound has room, and
    // a chart one texel out fails.
    EXPECT_LT(ink.in_plane_error(mk, m), 0.5 * texel) << "marker " << m;
    std::printf("obj marker %zu: centre off by %.4f mm, dark area %.3f mm^2 (pattern %.3f)\n", m,
                ink.in_plane_error(mk, m), ink.mass[m], dark_area);
  }
  // Outside the markers the atlas is the background (below one 8-bit level of 178).
  EXPECT_LT(ink.stray, 1.0 / 178);
}

TEST_F(FullColourExport, PlyVertexColoursPutEveryMarkerCentreWithinATenthOfAMillimetre) {
  auto mesh = geometry::read_mesh(scratch_->path("cone_vertex_colour.ply"));
  ASSERT_TRUE(mesh.is_ok()) << mesh.status().c_str();
  ASSERT_EQ(mesh->colours.size(), mesh->vertices.size());
  EXPECT_TRUE(mesh->is_watertight());
  const ExportOptions o;
  std::vector<double> f(mesh->vertices.size());
  double darkest = 0;
  for (std::size_t v = 0; v < f.size(); ++v) {
    f[v] = testing::darkness_of(mesh->colours[v], o);
    darkest = std::max(darkest, f[v]);
  }
  EXPECT_NEAR(darkest, 1.0, 1e-9);  // a naive marker's inside is exactly RGB (77, 77, 77)
  const testing::InkCentroids ink = testing::vertex_colour_ink(*mesh, f, *layout_);
  for (std::size_t m = 0; m < layout_->markers.size(); ++m) {
    // The requirement for a printed centre. Vertex colour blurs each edge
    // over one edge (a quarter of the 1.2 mm gap: 0.3 mm), symmetrically for a
    // point-symmetric marker, so the centroid stays far inside it.
    EXPECT_LT(ink.in_plane_error(layout_->markers[m], m), 0.1) << "marker " << m;
    std::printf("ply marker %zu: centre off by %.4f mm\n", m, ink.in_plane_error(layout_->markers[m], m));
  }
  EXPECT_LT(ink.stray, 1.0 / 178);
}

TEST_F(FullColourExport, ReportCountsTheMarkersAndItsFiles) {
  std::printf("%s", report_text(*report_).c_str());
  EXPECT_EQ(report_->check.markers.size(), 6u);
  EXPECT_NEAR(report_->check.smallest_feature_mm, 1.2, 1e-9);
  for (const char* f : {"cone_textured.obj", "cone_textured.mtl", "cone_atlas.png", "cone_vertex_colour.ply",
                        "print_report.txt", "print_report.json", "print_report.png"}) {
    EXPECT_TRUE(std::filesystem::exists(scratch_->path(f))) << f;
  }
}

TEST(Atlas, ChartsWithTheirGuttersNeverOverlap) {
  const auto layout = testing::cone_layout(12);
  ExportOptions o;
  o.dpi = 300;
  const MarkerPaint paint(layout, o.printed());  // every marker alike
  std::vector<RefineRegion> regions;
  for (const auto& m : layout.markers) regions.push_back({m.centre.cast<float>(), static_cast<float>(m.size), 1.2f});
  auto atlas = bake_atlas(refine_near(geometry::make_cone(), regions), paint, o);
  ASSERT_TRUE(atlas.is_ok()) << atlas.status().c_str();
  const cv::Rect whole(0, 0, atlas->darkness.cols, atlas->darkness.rows);
  const int g = o.gutter_texels;
  for (std::size_t i = 0; i < atlas->charts.size(); ++i) {
    const cv::Rect a(atlas->charts[i].texels.x - g, atlas->charts[i].texels.y - g,
                     atlas->charts[i].texels.width + 2 * g, atlas->charts[i].texels.height + 2 * g);
    EXPECT_EQ((a & whole), a) << "chart " << i << " leaves the atlas";
    for (std::size_t j = i + 1; j < atlas->charts.size(); ++j) {
      const cv::Rect b(atlas->charts[j].texels.x - g, atlas->charts[j].texels.y - g,
                       atlas->charts[j].texels.width + 2 * g, atlas->charts[j].texels.height + 2 * g);
      // A mip texel of level log2(g) holding a chart texel reaches at most g - 1
      // texels out: inside the chart's own gutter when the gutters are disjoint.
      EXPECT_EQ((a & b).area(), 0) << "charts " << i << " and " << j;
    }
  }
  // Every texture coordinate of a chart's triangle falls inside its chart.
  for (std::size_t t = 0; t < atlas->mesh.triangles.size(); ++t) {
    const cv::Rect r = atlas->charts[static_cast<std::size_t>(atlas->triangle_chart[t])].texels;
    for (const auto& uv : atlas->mesh.corner_uvs[t]) {
      const double x = uv.x() * atlas->darkness.cols, y = (1 - uv.y()) * atlas->darkness.rows;
      ASSERT_GE(x, r.x);
      ASSERT_LE(x, r.x + r.width);
      ASSERT_GE(y, r.y);
      ASSERT_LE(y, r.y + r.height);
    }
  }
}

TEST(MarkerColour, IsConfigurable) {
  testing::ScratchDir scratch("fabmark_colour_");
  ExportRequest rq = testing::cone_request(scratch.dir());
  rq.options.marker_rgb = {20, 40, 160};
  rq.options.background_rgb = {250, 245, 240};
  auto r = export_print(rq);
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  auto mesh = geometry::read_mesh(scratch.path("cone_vertex_colour.ply"));
  ASSERT_TRUE(mesh.is_ok()) << mesh.status().c_str();
  bool marker = false, background = false;
  for (const auto& c : mesh->colours) {
    marker |= c == Rgb{20, 40, 160};
    background |= c == Rgb{250, 245, 240};
  }
  EXPECT_TRUE(marker);
  EXPECT_TRUE(background);
}

TEST(SmoothingExport, BlurredMarkersKeepTheirCentres) {
  testing::ScratchDir scratch("fabmark_smoothing_");
  ExportRequest rq = testing::cone_request(scratch.dir());
  rq.options.appearance = markers::Appearance::smoothing;
  rq.options.smoothing_sigma_s = 0.05;  // what --sigma auto chose for 12 mm on the virtual rig
  auto r = export_print(rq);
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  auto mesh = geometry::read_mesh(scratch.path("cone_vertex_colour.ply"));
  ASSERT_TRUE(mesh.is_ok()) << mesh.status().c_str();
  std::vector<double> f(mesh->vertices.size());
  double darkest = 0;
  for (std::size_t v = 0; v < f.size(); ++v) {
    f[v] = testing::darkness_of(mesh->colours[v], rq.options);
    darkest = std::max(darkest, f[v]);
  }
  // The darkest point is inside a checker quadrant (the ring, 0.12 s wide, peaks at
  // 2 Phi(0.06 / 0.05) - 1 = 0.77): the quadrant {a, b > 0, r < 0.28} convolved
  // with the Gaussian, integrated here numerically at points near its middle.
  const double sigma = 0.05;
  double expected = 0;
  for (double pa = 0.10; pa <= 0.17; pa += 0.005) {
    for (double pb = pa; pb <= 0.17; pb += 0.005) {
      double sum = 0, weight = 0;
      for (double u = -4 * sigma; u <= 4 * sigma; u += sigma / 10) {
        for (double v = -4 * sigma; v <= 4 * sigma; v += sigma / 10) {
          const double g = std::exp(-(u * u + v * v) / (2 * sigma * sigma));
          const double a = pa + u, b = pb + v;
          sum += (a > 0 && b > 0 && a * a + b * b < 0.28 * 0.28) ? g : 0;
          weight += g;
        }
      }
      expected = std::max(expected, sum / weight);
    }
  }
  // Tolerance: one 8-bit level of the 178-level difference, the grid steps (0.005
  // s; sigma / 10) and the vertex spacing (0.025 s) on a flat maximum: 0.01.
  EXPECT_NEAR(darkest, expected, 0.01) << "expected " << expected;
  const auto ink = testing::vertex_colour_ink(*mesh, f, rq.layout);
  for (std::size_t m = 0; m < rq.layout.markers.size(); ++m) {
    // The blur is point-symmetric too: the 0.1 mm holds.
    EXPECT_LT(ink.in_plane_error(rq.layout.markers[m], m), 0.1) << "marker " << m;
  }
  // The tails reach 0.5 s + 3 sigma; beyond, under one 8-bit level.
  EXPECT_LT(ink.stray, 1.0 / 178);
}

}  // namespace
}  // namespace fabmark::fabrication
