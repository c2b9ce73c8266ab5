// SPDX-License-Identifier: MIT
// `fabmark export` as a user runs it: a spread layout on the cone exported for
// both printers (files, JSON report, re-imported meshes), and refusals that name
// the marker or the flag.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "app/geometry/mesh_io.hpp"
#include "app/markers/layout_io.hpp"
#include "platform/atomic_file.hpp"
#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

class ExportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    layout_ = scratch_.path("cone.yaml");
    const auto r = testing::run_fabmark("layout spread --object cone --markers 8 --size 12 -o " + layout_);
    ASSERT_EQ(r.status, 0) << r.out;
  }
  testing::ScratchDir scratch_{"fabmark_export_cli_"};
  std::string layout_;
};

TEST_F(ExportCli, FullColourWritesEveryFileAndAJsonReport) {
  const std::string dir = scratch_.path("naive");
  const auto r = testing::run_fabmark(
      "export --object cone --layout " + layout_ + " --appearance naive --printer fullcolour -o " + dir + " --json",
      false);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("\"marker_count\": 8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"smallest_feature_mm\": 1.2000"), std::string::npos) << r.out;
  for (const char* f : {"cone_textured.obj", "cone_textured.mtl", "cone_atlas.png", "cone_textured.3mf",
                        "cone_vertex_colour.ply", "print_report.txt", "print_report.json", "print_report.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  const auto ply = geometry::read_mesh(dir + "/cone_vertex_colour.ply");
  ASSERT_TRUE(ply.is_ok()) << ply.status().c_str();
  EXPECT_TRUE(ply->is_watertight());
  EXPECT_EQ(ply->colours.size(), ply->vertices.size());
}

TEST_F(ExportCli, DualFdmWritesTwoClosedBodies) {
  const std::string dir = scratch_.path("covering");
  // 0.6 mm inlays: spread markers sit near the rim, where 1 mm would leave under a layer of floor.
  const auto r = testing::run_fabmark("export --object cone --layout " + layout_ +
                                      " --appearance covering --printer dual-fdm --inlay-depth 0.6 -o " + dir);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"cone_white.stl", "cone_inlays.stl"}) {
    const auto m = geometry::read_mesh(dir + "/" + f);
    ASSERT_TRUE(m.is_ok()) << m.status().c_str();
    EXPECT_TRUE(m->is_watertight()) << f;
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/cone_dual.3mf"));
}

TEST_F(ExportCli, RefusalsNameTheMarkerOrTheFlag) {
  auto layout = markers::read_layout(layout_);
  ASSERT_TRUE(layout.is_ok()) << layout.status().c_str();
  layout->markers[3].centre += 1.0 * layout->markers[3].normal;
  layout->compute_distances();
  const std::string off = scratch_.path("off.yaml");
  ASSERT_TRUE(markers::write_layout(off, *layout));
  auto r = testing::run_fabmark("export --object cone --layout " + off +
                                " --appearance naive --printer fullcolour -o " + scratch_.path("x"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("off.yaml: markers[3].centre"), std::string::npos) << r.out;
  r = testing::run_fabmark("export --object cone --layout " + layout_ +
                           " --appearance smoothing --printer dual-fdm -o " + scratch_.path("x"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("--printer dual-fdm prints --appearance covering only"), std::string::npos) << r.out;
  r = testing::run_fabmark("export --object cone --layout " + layout_ + " --appearance naive --printer inkjet -o " +
                           scratch_.path("x"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--printer: expected fullcolour or dual-fdm"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace fabmark
