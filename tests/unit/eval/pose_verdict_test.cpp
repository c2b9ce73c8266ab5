// SPDX-License-Identifier: MIT
#include "app/eval/pose_verdict.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace fabmark::eval {
namespace {

// Three markers on a line 20 mm apart; the truth puts the object 500 mm in front
// of IR-left, unrotated, with markers 0 and 1 seen by IR-left and 2 by nobody.
struct Scene {
  markers::MarkerLayout layout;
  sim::GroundTruth truth;
  Scene() {
    for (int i = 0; i < 3; ++i) {
      markers::MarkerPlacement m;
      m.centre = Eigen::Vector3d(20.0 * i, 0, 0);
      layout.markers.push_back(m);
    }
    truth.pose.t = Eigen::Vector3d(0, 0, 500);
    for (int i = 0; i < 3; ++i) {
      sim::MarkerTruth t;
      t.centre_left = truth.pose.apply(layout.markers[static_cast<std::size_t>(i)].centre);
      t.left_visible = t.right_visible = i < 2;
      truth.markers.push_back(t);
    }
  }
};

TEST(PoseVerdict, TheTruePoseIsRightWithNoError) {
  const Scene s;
  const std::vector<int> used{0, 1};
  const PoseVerdict v = judge_pose(s.truth.pose, s.layout, s.truth, used);
  EXPECT_FALSE(v.wrong);
  EXPECT_EQ(v.seen, 2);
  EXPECT_NEAR(v.worst_mm, 0.0, 1e-9);
}

TEST(PoseVerdict, AMarkerMoreThanFiveMillimetresOffMakesItWrong) {
  const Scene s;
  const std::vector<int> used{0, 1};
  geometry::RigidTransform pose = s.truth.pose;
  pose.t.x() += 4.9;  // every seen marker 4.9 mm off: within the rule
  PoseVerdict v = judge_pose(pose, s.layout, s.truth, used);
  EXPECT_FALSE(v.wrong);
  EXPECT_NEAR(v.worst_mm, 4.9, 1e-9);
  EXPECT_NEAR(v.mean_mm, 4.9, 1e-9);
  pose.t.x() += 0.2;  // 5.1 mm
  v = judge_pose(pose, s.layout, s.truth, used);
  EXPECT_TRUE(v.wrong);
  EXPECT_NEAR(v.worst_mm, 5.1, 1e-9);
}

TEST(PoseVerdict, OnlyTheMarkersIrLeftSeesAreMeasured) {
  const Scene s;
  // Rotated 90 degrees about marker 0: marker 1 (seen) moves 28.3 mm, marker 2
  // (unseen) 56.6 mm; the worst is the seen one's.
  geometry::RigidTransform pose = s.truth.pose;
  pose.R = Eigen::AngleAxisd(EIGEN_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::vector<int> used{0, 1};
  const PoseVerdict v = judge_pose(pose, s.layout, s.truth, used);
  EXPECT_NEAR(v.worst_mm, 20.0 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(v.mean_mm, 10.0 * std::sqrt(2.0), 1e-9);
  EXPECT_TRUE(v.wrong);
}

TEST(PoseVerdict, AFitOnAMarkerNoCameraSeesIsWrongHoweverClose) {
  const Scene s;
  const std::vector<int> used{0, 1, 2};
  PoseVerdict v = judge_pose(s.truth.pose, s.layout, s.truth, used);
  EXPECT_TRUE(v.unseen_used);
  EXPECT_TRUE(v.wrong);
  const std::vector<int> beyond{0, 7};  // an index the truth does not have
  v = judge_pose(s.truth.pose, s.layout, s.truth, beyond);
  EXPECT_TRUE(v.wrong);
}

}  // namespace
}  // namespace fabmark::eval
