// SPDX-License-Identifier: MIT
// The tracker's search prior: constant velocity of the object's centre and
// constant angular velocity about it, from the last two poses.
#include "app/registration/motion_prior.hpp"

#include <gtest/gtest.h>

namespace fabmark::registration {
namespace {

const Eigen::Vector3d kCentre(3, -2, 40);  // model mm

// A screw motion: the centre moves 5 mm along a fixed direction per unit of time
// while the object turns 0.04 rad about a fixed axis through the centre.
geometry::RigidTransform screw_at(double time) {
  const Eigen::Matrix3d R =
      geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, -0.5, 0.8).normalized() * (0.04 * time)) *
      geometry::rotation_from_axis_angle(Eigen::Vector3d(1.4, 0.1, 0.3));
  const Eigen::Vector3d centre = Eigen::Vector3d(10, 20, 500) + time * Eigen::Vector3d(3, 4, 0);
  return {R, centre - R * kCentre};
}

double distance(const geometry::RigidTransform& a, const geometry::RigidTransform& b) {
  return (a.R - b.R).norm() + (a.t - b.t).norm();
}

TEST(MotionPrior, ExtrapolatesAScrewMotionExactly) {
  MotionPrior prior(kCentre);
  EXPECT_FALSE(prior.has_pose());
  prior.found(screw_at(10), 10);
  EXPECT_TRUE(prior.has_pose());
  // One pose: no velocity, the pose itself.
  EXPECT_LT(distance(prior.predict(11), screw_at(10)), 1e-12);
  prior.found(screw_at(11), 11);
  // The motion is exactly of the prior's kind: only rounding separates them.
  EXPECT_LT(distance(prior.predict(12), screw_at(12)), 1e-9);
  EXPECT_LT(distance(prior.predict(13), screw_at(13)), 1e-9);   // a dropped pair
  EXPECT_LT(distance(prior.predict(11), screw_at(11)), 1e-12);  // no time passed
}

TEST(MotionPrior, ScalesWithTheTimeBetweenPoses) {
  MotionPrior prior(kCentre);
  prior.found(screw_at(0), 0);
  prior.found(screw_at(0.5), 500);  // time in ns-like units, half a motion unit apart
  EXPECT_LT(distance(prior.predict(1000), screw_at(1.0)), 1e-9);
  EXPECT_LT(distance(prior.predict(750), screw_at(0.75)), 1e-9);
}

TEST(MotionPrior, AStaleVelocityOrAMissIsNotExtrapolated) {
  MotionPrior prior(kCentre);
  prior.found(screw_at(0), 0);
  prior.found(screw_at(1), 1);
  // Beyond kMaxGapIntervals the last pose is all the prior says.
  EXPECT_LT(distance(prior.predict(1 + 3), screw_at(4)), 1e-9);
  EXPECT_LT(distance(prior.predict(1 + 4), screw_at(1)), 1e-12);
  prior.missed();
  EXPECT_FALSE(prior.has_pose());
  // After a miss, one pose again gives no velocity.
  prior.found(screw_at(7), 7);
  EXPECT_LT(distance(prior.predict(8), screw_at(7)), 1e-12);
}

TEST(MotionPrior, APoseOutOfOrderStartsAgain) {
  MotionPrior prior(kCentre);
  prior.found(screw_at(5), 5);
  prior.found(screw_at(6), 6);
  prior.found(screw_at(2), 2);  // a clock that went back: no velocity from it
  EXPECT_LT(distance(prior.predict(3), screw_at(2)), 1e-12);
}

}  // namespace
}  // namespace fabmark::registration
