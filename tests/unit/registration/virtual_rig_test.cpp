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

#include <numbers>
#include <string>

#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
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

}  // namespace
}  // namespace fabmark::registration
