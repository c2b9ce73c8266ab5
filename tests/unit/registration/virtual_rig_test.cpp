// SPDX-License-Identifier: MIT
// Registration end to end on the virtual rig: the paper bunny with 22 evenly
// spread markers at the working centre, each appearance, from scratch and then
// tracked, within the targets (naive, smoothing: 0.5 px, 0.5 mm; covering: 0.8).
// Every frame after the first must come from the tracking fast path: between
// frames the bunny moves 0.5 mm and turns 0.01 rad, so a marker (at most 102 mm
// from the centre of the 127 x 99 x 126 mm box) moves at most 1.5 mm: 5.5 px on
// the IR images (f = 1800 px at 500 mm), inside the 12 px gate
// (RegistrationConfig::track_gate_px). A fall-back to full identification there
// is a failure of the fast path, not bad luck.
#include <gtest/gtest.h>

#include <array>
#include <numbers>
#include <string>

#include "app/geometry/primitives.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
#include "app/registration/objects_registration.hpp"
#include "app/registration/registration.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::registration {
namespace {

struct Case {
  markers::Appearance appearance;
  double max_px, max_mm;
};

class VirtualRigPose : public ::testing::TestWithParam<Case> {};

TEST_P(VirtualRigPose, BunnyWithinTargets) {
  const Case c = GetParam();
  auto bunny = markers::make_paper_bunny(std::string(FABMARK_TEST_DATA) + "/bunny.ply");
  ASSERT_TRUE(bunny.is_ok());
  markers::SpreadConfig sc;
  sc.markers = 22;
  auto layout = markers::spread_markers(*bunny, "bunny", sc);
  ASSERT_TRUE(layout.is_ok());
  const auto rig = rig::VirtualWorld::paper_default();
  sim::VirtualRig world(rig, render::SceneObject(*bunny, *layout, c.appearance));
  Registration reg(rig.ir, *layout, {});
  sim::GroundTruth truth;
  cv::Mat left, right;
  for (int frame = 0; frame < 3; ++frame) {
    const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2 - 0.35, 0, 0)) *
                              geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, -0.6 + 0.01 * frame));
    const Eigen::Vector3d centre = bunny->bounds().centre().cast<double>();
    world.set_pose({R, rig.working_centre_left + Eigen::Vector3d(0.5 * frame, 0, 0) - R * centre});
    world.render_ir_pair(true, 11 + static_cast<std::uint64_t>(frame), left, right);
    world.truth(truth);
    const PoseEstimate& e = reg.process(left, right);
    ASSERT_EQ(e.status, PoseStatus::ok) << "frame " << frame;
    EXPECT_EQ(e.tracked, frame > 0) << "frame " << frame;  // the first from scratch, then tracked
    double sum = 0;
    int seen = 0;
    for (std::size_t m = 0; m < layout->markers.size(); ++m) {
      if (!truth.markers[m].left_visible) continue;
      sum += (e.pose.apply(layout->markers[m].centre) - truth.markers[m].centre_left).norm();
      ++seen;
    }
    ASSERT_GT(seen, 3);
    std::printf("%s frame %d (%s): %zu markers, reprojection %.3f px, position %.3f mm\n",
                markers::to_string(c.appearance), frame, e.tracked ? "tracked" : "full", reg.markers_used().size(),
                e.reprojection_px, sum / seen);
    EXPECT_LT(e.reprojection_px, c.max_px);
    EXPECT_LT(sum / seen, c.max_mm);
  }
}

INSTANTIATE_TEST_SUITE_P(Appearances, VirtualRigPose,
                         ::testing::Values(Case{markers::Appearance::naive, 0.5, 0.5},
                                           Case{markers::Appearance::smoothing, 0.5, 0.5},
                                           Case{markers::Appearance::covering, 0.8, 0.8}));

// Two printed objects in one world: each drawn where it is nearer, each with its
// own truth, and both found by one ObjectsRegistration within the one-object
// targets (naive: 0.5 mm, above).
TEST(VirtualRigObjects, TwoObjectsAreDrawnByDepthAndFoundTogether) {
  const auto rig = rig::VirtualWorld::paper_default();
  const geometry::TriangleMesh cone = geometry::make_cone(40, 80, 128), cylinder = geometry::make_cylinder(30, 70, 128);
  markers::SpreadConfig c;
  c.markers = 14;
  const auto cone_layout = markers::spread_markers(cone, "cone", c);
  c.markers = 12;
  c.seed = 5;
  const auto cylinder_layout = markers::spread_markers(cylinder, "cylinder", c);
  ASSERT_TRUE(cone_layout.is_ok() && cylinder_layout.is_ok());
  sim::VirtualRig world(rig, render::SceneObject(cone, *cone_layout, markers::Appearance::naive));
  ASSERT_EQ(world.add_object(render::SceneObject(cylinder, *cylinder_layout, markers::Appearance::naive)), 1u);
  ASSERT_EQ(world.object_count(), 2u);
  const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2 - 0.25, 0, 0));
  const auto at = [&](const geometry::TriangleMesh& mesh, const Eigen::Vector3d& p) {
    return geometry::RigidTransform{R, p - R * mesh.bounds().centre().cast<double>()};
  };
  const Eigen::Vector3d w = rig.working_centre_left;
  sim::GroundTruth cone_truth, cylinder_truth;
  const auto visible = [](const sim::GroundTruth& t) {
    int n = 0;
    for (const auto& m : t.markers) n += m.left_visible ? 1 : 0;
    return n;
  };
  // The cylinder 150 mm nearer on the ray to the cone's centre hides the whole cone
  // from IR-left: 60 x 70 mm at 350 mm covers 86 x 100 mm at 500 mm, and the cone
  // is 80 x 80 mm.
  world.set_pose(0, at(cone, w));
  world.set_pose(1, at(cylinder, w * (350.0 / w.norm())));
  world.truth(0, cone_truth);
  world.truth(1, cylinder_truth);
  const int hidden_cone = visible(cone_truth);
  EXPECT_GT(visible(cylinder_truth), 3);
  // Side by side, nothing in the way.
  world.set_pose(1, at(cylinder, w + Eigen::Vector3d(90, 0, 10)));
  world.set_pose(0, at(cone, w + Eigen::Vector3d(-60, 0, 0)));
  world.truth(0, cone_truth);
  world.truth(1, cylinder_truth);
  std::printf("the cone's markers IR-left sees: %d behind the cylinder, %d beside it\n", hidden_cone,
              visible(cone_truth));
  EXPECT_EQ(hidden_cone, 0) << "the nearer cylinder hides the cone's markers";
  EXPECT_GT(visible(cone_truth), 3);
  cv::Mat left, right;
  world.render_ir_pair(true, 3, left, right);
  const std::array<markers::MarkerLayout, 2> layouts{*cone_layout, *cylinder_layout};
  ObjectsRegistration reg(rig.ir, layouts);
  const auto e = reg.process(left, right);
  for (std::size_t k = 0; k < 2; ++k) {
    ASSERT_EQ(e[k].status, PoseStatus::ok) << "object " << k;
    const sim::GroundTruth& t = k == 0 ? cone_truth : cylinder_truth;
    double sum = 0;
    int seen = 0;
    for (std::size_t m = 0; m < layouts[k].markers.size(); ++m) {
      if (!t.markers[m].left_visible) continue;
      sum += (e[k].pose.apply(layouts[k].markers[m].centre) - t.markers[m].centre_left).norm();
      ++seen;
    }
    ASSERT_GT(seen, 2);
    std::printf("object %zu: %zu markers, %.3f mm\n", k, reg.markers_used(k).size(), sum / seen);
    EXPECT_LT(sum / seen, 0.5);
  }
}

}  // namespace
}  // namespace fabmark::registration
