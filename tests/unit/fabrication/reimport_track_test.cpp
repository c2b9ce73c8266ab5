// SPDX-License-Identifier: MIT
// The printable files of a full-colour and a dual-extrusion export, read back and
// shown to the virtual rig in place of the analytic object (sim/printed_surface.hpp,
// sim/inlaid_print.hpp): the tracker finds the cone from each file, where the truth
// and the analytic markers put it. This is the check that the file a printer takes
// makes a trackable object.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/fabrication/exporter.hpp"
#include "app/geometry/bvh.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "app/registration/registration.hpp"
#include "app/render/scene_object.hpp"
#include "app/sim/inlaid_print.hpp"
#include "app/sim/printed_surface.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"
#include "tests/unit/fabrication/fabrication_fixture.hpp"

namespace fabmark::fabrication {
namespace {

class ReimportedPrint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new testing::ScratchDir("fabmark_reimport_");
    auto scene = sim::default_scene(rig());
    if (!scene) {
      status_ = new Status(scene.status());
      return;
    }
    scene_ = new sim::Scene(std::move(*scene));
    ExportRequest rq;
    rq.mesh = scene_->mesh;
    rq.object = "cone";
    rq.layout = scene_->layout;
    rq.layout_name = "cone_test_layout";
    rq.out_dir = scratch_->dir();
    auto r = export_print(rq);
    if (r.is_ok()) {
      rq.options.printer = Printer::dual_fdm;
      rq.options.appearance = markers::Appearance::covering;
      auto dual = export_print(rq);
      status_ = new Status(dual.is_ok() ? Status::ok() : dual.status());
    } else {
      status_ = new Status(r.status());
    }
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete status_;
    delete scratch_;
  }
  void SetUp() override { ASSERT_TRUE(status_->is_ok()) << status_->c_str(); }

  static const rig::VirtualWorld& rig() {
    static const rig::VirtualWorld world = rig::VirtualWorld::paper_default();
    return world;
  }
  // The same rig printing nominally: two filaments lay down no ink, so no dot gain
  // and no ink spread (markers/print_model.hpp) darken or blur the inlays, and the
  // analytic object a dual-extrusion print is compared with must not have them either.
  static const rig::VirtualWorld& filament_rig() {
    static const rig::VirtualWorld world = [] {
      rig::VirtualWorld w = rig::VirtualWorld::paper_default();
      w.print = markers::PrintModel{};
      return w;
    }();
    return world;
  }
  // The scene's pose turned about the cone's axis: other markers in view.
  static geometry::RigidTransform pose(double spin_rad) {
    geometry::RigidTransform p = scene_->trajectory.centre;
    const geometry::RigidTransform spin{geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, spin_rad)),
                                        Eigen::Vector3d::Zero()};
    return p * spin;
  }
  // The tracker's estimate from one IR pair of `object` (its printed surface
  // `printed`, or its analytic markers when null) at `at`.
  static registration::PoseEstimate track(const geometry::TriangleMesh& mesh,
                                          std::shared_ptr<const sim::PrintedSurface> printed,
                                          const geometry::RigidTransform& at, std::vector<int>& used,
                                          markers::Appearance appearance, const rig::VirtualWorld& in) {
    const markers::MarkerLayout none_or_layout = printed ? markers::MarkerLayout{} : scene_->layout;
    sim::VirtualRig world(in, render::SceneObject(mesh, none_or_layout, appearance));
    world.set_printed_surface(std::move(printed));
    world.set_pose(at);
    cv::Mat left, right;
    world.render_ir_pair(true, 7, left, right);
    registration::Registration tracker(in.ir, scene_->layout, registration::RegistrationConfig{});
    const registration::PoseEstimate e = tracker.estimate(left, right);
    used.assign(tracker.markers_used().begin(), tracker.markers_used().end());
    return e;
  }
  // The largest distance between where two poses put the layout's markers in `used`.
  static double marker_offset_mm(const geometry::RigidTransform& a, const geometry::RigidTransform& b,
                                 const std::vector<int>& used) {
    double worst = 0;
    for (const int i : used) {
      const Eigen::Vector3d c = scene_->layout.markers[static_cast<std::size_t>(i)].centre;
      worst = std::max(worst, (a.apply(c) - b.apply(c)).norm());
    }
    return worst;
  }

  // `appearance`: what the analytic object the file is compared with carries;
  // `in`: the rig both are rendered by; `min_found`: of the three poses, how many
  // the analytic object is found at (covering's low contrast loses the second).
  void expect_tracked_from(const std::string& file, markers::Appearance appearance = markers::Appearance::naive,
                           const rig::VirtualWorld& in = rig(), int min_found = 3) {
    auto printed = sim::read_printed_object(scratch_->path(file));
    ASSERT_TRUE(printed) << printed.status().c_str();
    int found = 0;
    for (const double spin : {0.0, 1.2, 2.5}) {
      const geometry::RigidTransform truth = pose(spin);
      std::vector<int> used, used_analytic;
      // The analytic object at the same pose and noise: the file must do what it
      // does (the comparison is of the file, not of a pose the tracker cannot do).
      const auto analytic = track(scene_->mesh, nullptr, truth, used_analytic, appearance, in);
      const auto e = track(printed->mesh, printed->surface, truth, used, appearance, in);
      EXPECT_EQ(e.status, analytic.status) << file << " spin " << spin;
      std::printf("%s, spin %.1f: %s on %zu markers, %.3f mm; analytic %s on %zu, %.3f mm\n", file.c_str(), spin,
                  registration::to_string(e.status), used.size(), marker_offset_mm(e.pose, truth, used),
                  registration::to_string(analytic.status), used_analytic.size(),
                  marker_offset_mm(analytic.pose, truth, used_analytic));
      if (e.status != registration::PoseStatus::ok || analytic.status != registration::PoseStatus::ok) continue;
      ++found;
      ASSERT_GE(used.size(), 4u) << file << " spin " << spin;
      // The paper's pose-error target for the tracker (0.5 mm; section 4.2 gives
      // 0.8-1.4 mm for the projected cross-hairs), at every marker it used.
      EXPECT_LE(marker_offset_mm(e.pose, truth, used), 0.5) << file << " spin " << spin;
      EXPECT_LE(marker_offset_mm(analytic.pose, truth, used_analytic), 0.5) << spin;
    }
    EXPECT_GE(found, min_found) << file;
  }

  static testing::ScratchDir* scratch_;
  static sim::Scene* scene_;
  static Status* status_;
};
testing::ScratchDir* ReimportedPrint::scratch_ = nullptr;
sim::Scene* ReimportedPrint::scene_ = nullptr;
Status* ReimportedPrint::status_ = nullptr;

TEST_F(ReimportedPrint, TheTrackerFindsTheConeFromTheTexturedObj) { expect_tracked_from("cone_textured.obj"); }

TEST_F(ReimportedPrint, TheTrackerFindsTheConeFromTheVertexColouredPly) {
  expect_tracked_from("cone_vertex_colour.ply");
}

TEST_F(ReimportedPrint, TheTrackerFindsTheConeFromTheDualExtrusionPair) {
  // At the second pose the nominal covering object itself is ambiguous (five
  // markers found in each image, four matched): the pair must be too.
  expect_tracked_from("cone_white.stl", markers::Appearance::covering, filament_rig(), 2);
}

TEST_F(ReimportedPrint, TheInlaidPrintShowsTheCoveringOpticsOverEachMarker) {
  // Read back, the pair's cover is the export's default 0.4 mm (float coordinates
  // of a 100 mm object: 1e-4 mm), and through it each marker looks as the analytic
  // covering object does (render::AppearanceOptics::of): inside a dark checker
  // quadrant, at (0.12 s, 0.12 s) from the centre, the IR band's blur (0.36 mm,
  // taps at 1.2 sigma) stays inside the quadrant, so the IR reflectance is the
  // covering's exactly; the visible band's blur (1.2 mm) reaches the light
  // quadrants, so it lies strictly between the covering's and the white's; 3 mm
  // outside the ring no tap reaches an inlay and both bands are white.
  auto bodies = sim::read_dual_bodies(scratch_->path("cone_white.stl"));
  ASSERT_TRUE(bodies) << bodies.status().c_str();
  EXPECT_NEAR(bodies->cover_mm, 0.4, 1e-3);
  auto print = sim::InlaidPrint::create(bodies->outer, std::move(bodies->inlays), sim::InlayOptics::covering(0.4));
  ASSERT_TRUE(print) << print.status().c_str();
  const geometry::Bvh surface(bodies->outer);
  const auto optics = render::AppearanceOptics::of(markers::Appearance::covering);
  const auto at = [&](const Eigen::Vector3d& p) {
    const geometry::ClosestPoint c = surface.closest_point(p.cast<float>());
    return (*print)->reflectance(c.point, c.triangle);
  };
  for (std::size_t k = 0; k < scene_->layout.markers.size(); ++k) {
    const auto& m = scene_->layout.markers[k];
    const Eigen::Vector2f dark = at(m.centre + 0.12 * m.size * (m.tangent + m.bitangent()));
    EXPECT_NEAR(dark.x(), optics.ir_reflectance, 1e-4) << "marker " << k;
    EXPECT_GT(dark.y(), optics.visible_reflectance + 0.01) << "marker " << k;
    EXPECT_LT(dark.y(), 0.99) << "marker " << k;
    const Eigen::Vector2f white = at(m.centre + (0.5 * m.size + 3.0) * m.tangent);
    EXPECT_EQ(white.x(), 1.f) << "marker " << k;
    EXPECT_EQ(white.y(), 1.f) << "marker " << k;
  }
}

TEST(DualBodies, AnStlThatIsNotAWhiteBodyOrHasNoInlaysBesideItIsRefused) {
  testing::ScratchDir dir("fabmark_dual_refuse_");
  ASSERT_TRUE(geometry::write_stl(dir.path("cube.stl"), geometry::make_cube()).is_ok());
  const auto plain = sim::read_printed_object(dir.path("cube.stl"));
  ASSERT_FALSE(plain);
  EXPECT_NE(std::string(plain.status().c_str()).find("give the dual-extrusion pair's white body"), std::string::npos)
      << plain.status().c_str();
  ASSERT_TRUE(geometry::write_stl(dir.path("cube_white.stl"), geometry::make_cube()).is_ok());
  const auto alone = sim::read_printed_object(dir.path("cube_white.stl"));
  ASSERT_FALSE(alone);
  EXPECT_NE(std::string(alone.status().c_str()).find("needs its inlays beside it"), std::string::npos)
      << alone.status().c_str();
  // Two bodies that share no cavity: not a pair.
  ASSERT_TRUE(geometry::write_stl(dir.path("cube_inlays.stl"), geometry::make_cube()).is_ok());
  const auto unpaired = sim::read_printed_object(dir.path("cube_white.stl"));
  ASSERT_FALSE(unpaired);
  EXPECT_NE(std::string(unpaired.status().c_str()).find("not a dual-extrusion pair"), std::string::npos)
      << unpaired.status().c_str();
}

TEST(PrintedSurface, RefusesAMeshWithoutColoursOrTextureCoordinates) {
  const geometry::TriangleMesh bare = geometry::make_cube();
  const auto textured = sim::PrintedSurface::textured(bare, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(255)), "cube.obj");
  ASSERT_FALSE(textured);
  EXPECT_STREQ(textured.status().c_str(), "cube.obj: the mesh has no texture coordinates");
  const auto coloured = sim::PrintedSurface::vertex_coloured(bare, "cube.ply");
  ASSERT_FALSE(coloured);
  EXPECT_STREQ(coloured.status().c_str(), "cube.ply: the mesh has no per-vertex colours");
}

}  // namespace
}  // namespace fabmark::fabrication
