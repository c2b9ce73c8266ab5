// SPDX-License-Identifier: MIT
// Dual-extrusion export of the paper's cone (covering), re-imported from its STL
// pair and its 3MF: both bodies closed, the inlays wholly inside the object under
// the full cover, the bodies not intersecting and filling the object (sampled),
// the volumes summing to the original's, every marker's inlay centred on the layout's centre; and the
// full-colour 3MF read back part by part with its texture.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/fabrication/exporter.hpp"
#include "app/fabrication/inlay_bodies.hpp"
#include "app/fabrication/zip_writer.hpp"
#include "app/geometry/bvh.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "platform/atomic_file.hpp"
#include "tests/unit/fabrication/fabrication_fixture.hpp"
#include "tests/unit/fabrication/ink_measure.hpp"
#include "tests/unit/fabrication/package_reader.hpp"

namespace fabmark::fabrication {
namespace {

class DualFdmExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new testing::ScratchDir("fabmark_dual_");
    ExportRequest rq = testing::cone_request(scratch_->dir());
    rq.options.printer = Printer::dual_fdm;
    rq.options.appearance = markers::Appearance::covering;
    auto r = export_print(rq);
    status_ = new Status(r.is_ok() ? Status::ok() : r.status());
    if (r.is_ok()) report_ = new PrintReport(*r);
  }
  static void TearDownTestSuite() {
    delete report_;
    delete status_;
    delete scratch_;
  }
  void SetUp() override { ASSERT_TRUE(status_->is_ok()) << status_->c_str(); }

  static testing::ScratchDir* scratch_;
  static Status* status_;
  static PrintReport* report_;
};
testing::ScratchDir* DualFdmExport::scratch_ = nullptr;
Status* DualFdmExport::status_ = nullptr;
PrintReport* DualFdmExport::report_ = nullptr;

// Crossings along a ray off every axis: odd is inside.
bool inside_along(const geometry::Bvh& bvh, const Eigen::Vector3f& p, const Eigen::Vector3f& d) {
  Eigen::Vector3f o = p;
  int crossings = 0;
  while (const auto hit = bvh.intersect(o, d)) {
    ++crossings;
    o += (hit->t + 1e-4f) * d;
    if (crossings > 1000) break;
  }
  return crossings % 2 == 1;
}

bool inside(const geometry::Bvh& bvh, const Eigen::Vector3f& p) {
  return inside_along(bvh, p, Eigen::Vector3f(0.31f, -0.52f, 0.79f).normalized());
}

// A ray's parity fails where it grazes the edge between two triangles (float
// rounding leaves a crack there, or a second hit); three rays in unrelated
// directions fail together with a chance of the square of that: the majority.
bool inside_by_three(const geometry::Bvh& bvh, const Eigen::Vector3f& p) {
  const int votes = (inside(bvh, p) ? 1 : 0) +
                    (inside_along(bvh, p, Eigen::Vector3f(-0.67f, 0.23f, 0.41f).normalized()) ? 1 : 0) +
                    (inside_along(bvh, p, Eigen::Vector3f(0.12f, 0.88f, -0.35f).normalized()) ? 1 : 0);
  return votes >= 2;
}

TEST_F(DualFdmExport, BodiesAreClosedAndFillTheOriginalVolume) {
  auto white = geometry::read_mesh(scratch_->path("cone_white.stl"));
  auto inlays = geometry::read_mesh(scratch_->path("cone_inlays.stl"));
  ASSERT_TRUE(white.is_ok()) << white.status().c_str();
  ASSERT_TRUE(inlays.is_ok()) << inlays.status().c_str();
  // Every edge shared by exactly two faces, once each way (the STL reader welds corners).
  EXPECT_TRUE(white->is_watertight());
  EXPECT_TRUE(inlays->is_watertight());
  const double original = enclosed_volume(geometry::make_cone());
  const double v_white = enclosed_volume(*white), v_inlays = enclosed_volume(*inlays);
  std::printf("volumes: original %.4f mm^3, white %.4f, inlays %.4f, sum - original %.2e\n", original, v_white,
              v_inlays, v_white + v_inlays - original);
  EXPECT_GT(v_inlays, 0);
  // The white body is the original surface plus the inlays' shells reversed, so
  // the sum is the original up to the rounding of float coordinates in a 100 mm
  // object summed over 1e5 triangles: 1e-7 relative per term, 1e-5 of the whole.
  EXPECT_NEAR(v_white + v_inlays, original, 1e-5 * original);
  // Each marker's inlays are its dark area times the depth (a prism with walls
  // along n holds depth x its outline's area whatever the top's shape). The
  // outline moves with the cover by cover x the side's curvature across
  // (0.4 mm x 0.894 / 30 mm): 1.2%; the checker inset takes 0.5%.
  const double dark_area = M_PI * 144 * (0.25 - 0.1444 + 0.0392);
  EXPECT_NEAR(v_inlays, 6 * dark_area * 1.0, 0.02 * 6 * dark_area);
}

TEST_F(DualFdmExport, InlaysLieInsideTheObjectUnderTheFullCover) {
  auto inlays = geometry::read_mesh(scratch_->path("cone_inlays.stl"));
  ASSERT_TRUE(inlays.is_ok()) << inlays.status().c_str();
  const auto cone = geometry::make_cone();
  const geometry::Bvh bvh(cone);
  double least = 1e30;
  std::size_t outside = 0;
  auto probe = [&](const Eigen::Vector3f& p) {
    if (!inside(bvh, p)) ++outside;
    least = std::min(least, static_cast<double>(bvh.closest_point(p).distance));
  };
  for (const auto& v : inlays->vertices) probe(v);
  for (const auto& t : inlays->triangles)
    probe((inlays->vertices[t[0]] + inlays->vertices[t[1]] + inlays->vertices[t[2]]) / 3.0f);
  std::printf("inlays: %zu vertices, nearest to the surface %.4f mm (cover 0.4)\n", inlays->vertices.size(), least);
  EXPECT_EQ(outside, 0u);
  // The cover is laid along each facet's normal; a triangle centroid of the top can
  // sit closer by the top mesh's sagitta (0.5 mm spacing: 0.5^2 / (8 x 30 mm) = 0.001 mm).
  EXPECT_GT(least, 0.4 - 0.002);
}

TEST_F(DualFdmExport, TheBodiesDoNotIntersectAndTogetherFillTheObject) {
  // Sampled on a grid through each marker's inlays, from above the surface to
  // below the inlays' floor: every point inside the object must lie in exactly one
  // body, every point outside it in none. Each point is classified by three rays
  // (inside_by_three: one ray's parity failed at 5 of 378,000 points, where it
  // grazed a triangle edge), so the counts are asserted exactly: an overlap one
  // grid cell thick (0.1 mm) under a marker would hold hundreds of points.
  auto white = geometry::read_mesh(scratch_->path("cone_white.stl"));
  auto inlays = geometry::read_mesh(scratch_->path("cone_inlays.stl"));
  ASSERT_TRUE(white.is_ok()) << white.status().c_str();
  ASSERT_TRUE(inlays.is_ok()) << inlays.status().c_str();
  const auto cone = geometry::make_cone();
  const geometry::Bvh in_cone(cone), in_white(*white), in_inlays(*inlays);
  const auto layout = testing::cone_layout(12);
  const double step_t = 0.2, step_n = 0.1;  // mm, across the marker and along its normal
  std::size_t points = 0, in_inlay = 0, both = 0, neither_inside = 0, outside_but_in_a_body = 0;
  for (const auto& mk : layout.markers) {
    const double half = 0.5 * mk.size + 0.5;
    for (double a = -half + 0.0137; a < half; a += step_t) {
      for (double b = -half + 0.0291; b < half; b += step_t) {
        if (std::hypot(a, b) > half) continue;  // the marker's disc and a 0.5 mm rim
        // From 0.2 mm above the surface to 0.3 mm below the inlays' floor (cover 0.4 + depth 1).
        for (double h = 0.2 - 0.0071; h > -1.7; h -= step_n) {
          const Eigen::Vector3f p = (mk.centre + a * mk.tangent + b * mk.bitangent() + h * mk.normal).cast<float>();
          const bool object = inside_by_three(in_cone, p), w = inside_by_three(in_white, p),
                     i = inside_by_three(in_inlays, p);
          ++points;
          in_inlay += i ? 1 : 0;
          both += (w && i) ? 1 : 0;
          if (object && !w && !i) ++neither_inside;
          if (!object && (w || i)) ++outside_but_in_a_body;
        }
      }
    }
  }
  const double cell = step_t * step_t * step_n;
  std::printf("%zu points: inlays %.3f mm^3 sampled, overlap %zu, gaps %zu, outside the object %zu\n", points,
              static_cast<double>(in_inlay) * cell, both, neither_inside, outside_but_in_a_body);
  EXPECT_GT(in_inlay, 0u);
  EXPECT_EQ(both, 0u) << "intersection volume " << static_cast<double>(both) * cell << " mm^3";
  EXPECT_EQ(neither_inside, 0u) << "unfilled volume " << static_cast<double>(neither_inside) * cell << " mm^3";
  EXPECT_EQ(outside_but_in_a_body, 0u);
}

TEST_F(DualFdmExport, EveryInlayIsCentredOnItsMarker) {
  auto inlays = geometry::read_mesh(scratch_->path("cone_inlays.stl"));
  ASSERT_TRUE(inlays.is_ok()) << inlays.status().c_str();
  const auto layout = testing::cone_layout(12);
  std::vector<Eigen::Vector3d> moment(layout.markers.size(), Eigen::Vector3d::Zero());
  std::vector<double> volume(layout.markers.size(), 0);
  for (const auto& t : inlays->triangles) {
    const Eigen::Vector3d a = inlays->vertices[t[0]].cast<double>(), b = inlays->vertices[t[1]].cast<double>(),
                          c = inlays->vertices[t[2]].cast<double>();
    const Eigen::Vector3d centroid = (a + b + c) / 3;
    for (std::size_t m = 0; m < layout.markers.size(); ++m) {
      if ((centroid - layout.markers[m].centre).norm() > layout.markers[m].size) continue;
      // Tetrahedron (0, a, b, c): volume and centroid (a + b + c) / 4; each
      // marker's shells are closed, so the sums are its inlays' volume and moment.
      const double v = a.dot(b.cross(c)) / 6;
      volume[m] += v;
      moment[m] += v * (a + b + c) / 4;
    }
  }
  for (std::size_t m = 0; m < layout.markers.size(); ++m) {
    const auto& mk = layout.markers[m];
    const Eigen::Vector3d d = moment[m] / volume[m] - mk.centre;
    const double off = std::hypot(d.dot(mk.tangent), d.dot(mk.bitangent()));
    std::printf("inlay %zu: %.3f mm^3, centre off by %.4f mm\n", m, volume[m], off);
    // The 0.1 mm. The inlays are point-symmetric about the centre; what
    // moves them is the cover laid along the facet normal rather than the marker's
    // (1.9 degrees apart on the 96-sided cone: 0.4 mm x sin 1.9 deg = 0.013 mm).
    EXPECT_LT(off, 0.1) << "marker " << m;
  }
}

TEST_F(DualFdmExport, ThreeMfHoldsBothBodiesWithTwoBaseMaterials) {
  auto bytes = read_file(scratch_->path("cone_dual.3mf"));
  ASSERT_TRUE(bytes.is_ok()) << bytes.status().c_str();
  std::string error;
  const auto parts = testing::read_zip(*bytes, error);
  ASSERT_FALSE(parts.empty()) << error;
  ASSERT_EQ(parts.count("[Content_Types].xml"), 1u);
  ASSERT_EQ(parts.count("_rels/.rels"), 1u);
  ASSERT_EQ(parts.count("3D/3dmodel.model"), 1u);
  EXPECT_NE(parts.at("_rels/.rels").find("Target=\"/3D/3dmodel.model\""), std::string::npos);
  const std::string& model = parts.at("3D/3dmodel.model");
  EXPECT_NE(model.find("unit=\"millimeter\""), std::string::npos);
  const auto bases = testing::elements(model, "base");
  ASSERT_EQ(bases.size(), 2u);
  EXPECT_EQ(testing::attribute(bases[0], "displaycolor"), "#FFFFFF");
  EXPECT_EQ(testing::attribute(bases[1], "displaycolor"), "#4D4D4D");  // RGB 77, 77, 77
  const auto objects = testing::model_objects(model);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(testing::elements(model, "item").size(), 2u);
  double sum = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(objects[i].pid, "1");
    EXPECT_EQ(objects[i].pindex, std::to_string(i));
    EXPECT_TRUE(objects[i].mesh.is_watertight()) << objects[i].name;
    sum += enclosed_volume(objects[i].mesh);
  }
  const double original = enclosed_volume(geometry::make_cone());
  EXPECT_NEAR(sum, original, 1e-5 * original);  // as for the STL pair
}

TEST(FullColourThreeMf, TextureGroupPutsEveryMarkerCentreWithinHalfATexel) {
  testing::ScratchDir scratch("fabmark_3mf_");
  const ExportRequest rq = testing::cone_request(scratch.dir());
  auto r = export_print(rq);
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  auto bytes = read_file(scratch.path("cone_textured.3mf"));
  ASSERT_TRUE(bytes.is_ok()) << bytes.status().c_str();
  std::string error;
  const auto parts = testing::read_zip(*bytes, error);
  ASSERT_FALSE(parts.empty()) << error;
  ASSERT_EQ(parts.count("3D/Textures/atlas.png"), 1u);
  ASSERT_EQ(parts.count("3D/_rels/3dmodel.model.rels"), 1u);
  EXPECT_NE(parts.at("3D/_rels/3dmodel.model.rels").find("Target=\"/3D/Textures/atlas.png\""), std::string::npos);
  EXPECT_NE(parts.at("[Content_Types].xml").find("Extension=\"png\""), std::string::npos);
  const std::string& model = parts.at("3D/3dmodel.model");
  ASSERT_EQ(testing::elements(model, "m:texture2d").size(), 1u);
  ASSERT_EQ(testing::elements(model, "m:texture2dgroup").size(), 1u);
  const auto objects = testing::model_objects(model);
  ASSERT_EQ(objects.size(), 1u);
  const auto& mesh = objects[0].mesh;
  ASSERT_EQ(mesh.corner_uvs.size(), mesh.triangles.size());
  EXPECT_TRUE(mesh.is_watertight());
  auto atlas = image::decode_image(parts.at("3D/Textures/atlas.png"), "atlas.png");
  ASSERT_TRUE(atlas.is_ok()) << atlas.status().c_str();
  const ExportOptions o;
  const auto ink = testing::atlas_ink(mesh, *atlas, rq.layout, o);
  for (std::size_t m = 0; m < rq.layout.markers.size(); ++m) {
    // As for the OBJ: half a 600 dpi texel (0.021 mm).
    EXPECT_LT(ink.in_plane_error(rq.layout.markers[m], m), 0.5 * o.texel_mm()) << "marker " << m;
  }
  EXPECT_LT(ink.stray, 1.0 / 178);
}

TEST(DualFdm, RefusesAnOpenMeshAndAnInlayThroughAThinWall) {
  // A plate 1 mm thick cannot hold a 1 mm inlay under a 0.4 mm cover (nor 0.45 mm:
  // the floor under it would be 0.15 mm, less than one 0.2 mm layer).
  const auto plate = geometry::make_plate(60, 60, 1.0);
  markers::MarkerLayout l;
  l.mesh = "plate";
  markers::MarkerPlacement m;
  m.size = 12;
  l.markers.push_back(m);
  ExportOptions o;
  o.printer = Printer::dual_fdm;
  o.appearance = markers::Appearance::covering;
  auto r = make_inlay_bodies(plate, l, o, "plate.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().message().find("plate.yaml: markers[0]"), std::string::npos) << r.status().c_str();
  o.inlay_depth_mm = 0.45;
  r = make_inlay_bodies(plate, l, o, "plate.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().message().find("markers[0]: its inlay's bottom"), std::string::npos) << r.status().c_str();
  o.inlay_depth_mm = 0.35;  // 0.25 mm of floor
  r = make_inlay_bodies(plate, l, o, "plate.yaml");
  EXPECT_TRUE(r.is_ok()) << r.status().c_str();
  auto open = plate;
  open.triangles.pop_back();
  r = make_inlay_bodies(open, l, o, "plate.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().message().find("not closed"), std::string::npos) << r.status().c_str();
}

TEST(ZipWriter, StoredEntriesReadBack) {
  ZipWriter zip;
  ASSERT_TRUE(zip.add("a.txt", "hello"));
  ASSERT_TRUE(zip.add("dir/b.bin", std::string("\0\1\2", 3)));
  EXPECT_FALSE(zip.add("/absolute", "x"));
  auto bytes = zip.finish();
  ASSERT_TRUE(bytes.is_ok());
  std::string error;
  const auto parts = testing::read_zip(*bytes, error);
  ASSERT_EQ(parts.size(), 2u) << error;
  EXPECT_EQ(parts.at("a.txt"), "hello");
  EXPECT_EQ(parts.at("dir/b.bin"), std::string("\0\1\2", 3));
  // A flipped byte in an entry's data breaks its CRC.
  std::string bad = *bytes;
  bad[30 + 5] ^= 1;
  EXPECT_TRUE(testing::read_zip(bad, error).empty());
  EXPECT_NE(error.find("CRC"), std::string::npos);
}

}  // namespace
}  // namespace fabmark::fabrication
