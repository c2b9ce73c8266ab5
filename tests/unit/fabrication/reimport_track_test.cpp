// SPDX-License-Identifier: MIT
// The printable files of a full-colour export, read back and shown to the virtual
// rig in place of the analytic object (sim/printed_surface.hpp): the tracker finds
// the cone from each file, where the truth and the analytic markers put it. This is
// the check that the file a printer takes makes a trackable object.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/fabrication/exporter.hpp"
#include "app/registration/registration.hpp"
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
    status_ = new Status(r.is_ok() ? Status::ok() : r.status());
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
                                          const geometry::RigidTransform& at, std::vector<int>& used) {
    const markers::MarkerLayout none_or_layout = printed ? markers::MarkerLayout{} : scene_->layout;
    sim::VirtualRig world(rig(), render::SceneObject(mesh, none_or_layout, markers::Appearance::naive));
    world.set_printed_surface(std::move(printed));
    world.set_pose(at);
    cv::Mat left, right;
    world.render_ir_pair(true, 7, left, right);
    registration::Registration tracker(rig().ir, scene_->layout, registration::RegistrationConfig{});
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

  void expect_tracked_from(const std::string& file) {
    auto printed = sim::read_printed_object(scratch_->path(file));
    ASSERT_TRUE(printed) << printed.status().c_str();
    for (const double spin : {0.0, 1.2, 2.5}) {
      const geometry::RigidTransform truth = pose(spin);
      std::vector<int> used, used_analytic;
      const auto e = track(printed->mesh, printed->surface, truth, used);
      ASSERT_EQ(e.status, registration::PoseStatus::ok) << file << " spin " << spin;
      ASSERT_GE(used.size(), 4u) << file << " spin " << spin;
      // The paper's pose-error target for the tracker (0.5 mm; section 4.2 gives
      // 0.8-1.4 mm for the projected cross-hairs), at every marker it used.
      EXPECT_LE(marker_offset_mm(e.pose, truth, used), 0.5) << file << " spin " << spin;
      // The analytic object at the same pose and noise meets the same target: the
      // comparison is of the file, not of a pose the tracker cannot do.
      const auto analytic = track(scene_->mesh, nullptr, truth, used_analytic);
      ASSERT_EQ(analytic.status, registration::PoseStatus::ok) << spin;
      EXPECT_LE(marker_offset_mm(analytic.pose, truth, used_analytic), 0.5) << spin;
    }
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
