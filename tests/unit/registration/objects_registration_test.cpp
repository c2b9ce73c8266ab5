// SPDX-License-Identifier: MIT
// Several objects in one stereo frame: each found with its own layout, tracked in
// windows, never given another object's rings, and no pose for a layout that is
// not in view or that another layout explains as well.
#include "app/registration/objects_registration.hpp"

#include <gtest/gtest.h>

#include <array>
#include <numbers>

#include "app/geometry/primitives.hpp"
#include "app/markers/spread.hpp"
#include "tests/unit/registration/scene.hpp"

namespace fabmark::registration {
namespace {

const markers::MarkerLayout& cone_layout() {
  static const markers::MarkerLayout layout = *markers::spread_markers(geometry::make_cone(), "cone", {});
  return layout;
}

const markers::MarkerLayout& cylinder_layout() {
  static const markers::MarkerLayout layout = [] {
    markers::SpreadConfig c;
    c.markers = 14;
    c.seed = 7;
    return *markers::spread_markers(geometry::make_cylinder(35, 90, 96), "cylinder", c);
  }();
  return layout;
}

// An upright object (model +z to camera -y) whose point `centre` (model frame) sits at `at`.
geometry::RigidTransform upright(double yaw, double tilt, const Eigen::Vector3d& centre, const Eigen::Vector3d& at) {
  const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(tilt, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, yaw));
  return {R, at - R * centre};
}

// The cone on the left, the cylinder on the right, 150 mm apart at 500 mm; frame
// f moves them apart in opposite senses (turning and sliding).
std::array<geometry::RigidTransform, 2> side_by_side(int f) {
  return {upright(0.3 + 0.03 * f, 0.2, {0, 0, 50}, {-75.0 + 2.0 * f, 0, 500}),
          upright(-0.4 - 0.04 * f, 0.15, {0, 0, 45}, {75.0, -1.5 * f, 510})};
}

// Every observation an object's pose rests on is one of its own markers, seen
// where that marker is: within 1 px of its projection (the chart's exact truth;
// the nearest other ring is a ring diameter, over 20 px, away).
void expect_own_rings(const ObjectsRegistration& reg, std::size_t k, const geometry::StereoPair& pair,
                      const markers::MarkerLayout& layout, const geometry::RigidTransform& truth) {
  const auto used = reg.markers_used(k);
  const auto obs = reg.observations(k);
  ASSERT_EQ(used.size(), obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Eigen::Vector3d X = truth.apply(layout.markers[static_cast<std::size_t>(used[i])].centre);
    if (obs[i].has_left) {
      EXPECT_LT((*pair.left.project(X) - obs[i].px_left).norm(), 1.0) << "object " << k;
    }
    if (obs[i].has_right) {
      EXPECT_LT((*pair.right.project(pair.right_from_left.apply(X)) - obs[i].px_right).norm(), 1.0) << "object " << k;
    }
  }
}

TEST(ObjectsRegistration, TwoObjectsAreFoundInOneFrameThenTrackedInWindows) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  const std::array<markers::MarkerLayout, 2> layouts{cone_layout(), cylinder_layout()};
  ObjectsRegistration reg(pair, layouts);
  for (int f = 0; f < 5; ++f) {
    const auto poses = side_by_side(f);
    markers::ChartLighting light;
    light.seed = 20 + static_cast<std::uint64_t>(f);
    const auto img = test::render_objects(pair, poses, layouts, tex, light);
    const auto e = reg.process(img.left, img.right);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_EQ(reg.windowed(), f > 0) << "frame " << f;
    for (std::size_t k = 0; k < 2; ++k) {
      ASSERT_EQ(e[k].status, PoseStatus::ok) << "frame " << f << " object " << k;
      EXPECT_EQ(e[k].tracked, f > 0);
      const double err = test::marker_position_error_mm(layouts[k], poses[k], e[k].pose);
      std::printf("frame %d object %zu: %s, %zu markers, %.3f mm, %.2f ms the frame\n", f, k,
                  e[k].tracked ? "tracked" : "identified", reg.markers_used(k).size(), err, reg.timings().total);
      // The one-object tracker is held to 0.5 mm on these charts (registration_test's
      // EndToEnd, naive): sharing the frame must not cost accuracy.
      EXPECT_LT(err, 0.5);
      EXPECT_GE(reg.markers_used(k).size(), 3u);
      expect_own_rings(reg, k, pair, layouts[k], poses[k]);
    }
  }
}

// Both objects fast and in opposite senses: 7 mm a pair (20 px at 500 mm in these
// cameras, beyond the 12 px gate round a marker predicted from the last pose), the
// cone down the image and the cylinder up it, turning. Each is predicted from its
// own last two poses: from the third pair on both are tracked in windows.
TEST(ObjectsRegistration, FastObjectsAreTrackedFromTheirOwnVelocities) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  const std::array<markers::MarkerLayout, 2> layouts{cone_layout(), cylinder_layout()};
  ObjectsRegistration reg(pair, layouts);
  for (int f = 0; f < 7; ++f) {
    const std::array<geometry::RigidTransform, 2> poses{
        upright(0.3 + 0.03 * f, 0.2, {0, 0, 50}, {-75.0, -21.0 + 7.0 * f, 500}),
        upright(-0.4 - 0.04 * f, 0.15, {0, 0, 45}, {75.0, 21.0 - 7.0 * f, 510})};
    const auto img = test::render_objects(pair, poses, layouts, tex);
    const auto e = reg.process(img.left, img.right);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_EQ(reg.windowed(), f >= 2) << "frame " << f;
    for (std::size_t k = 0; k < 2; ++k) {
      ASSERT_EQ(e[k].status, PoseStatus::ok) << "frame " << f << " object " << k;
      EXPECT_EQ(e[k].tracked, f >= 2) << "frame " << f << " object " << k;
      // As the still pair above: 0.5 mm, the one-object tracker's target.
      EXPECT_LT(test::marker_position_error_mm(layouts[k], poses[k], e[k].pose), 0.5);
      expect_own_rings(reg, k, pair, layouts[k], poses[k]);
    }
  }
}

TEST(ObjectsRegistration, AnObjectOutOfViewGetsNoPoseAndIsSearchedForEveryFrame) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  const std::array<markers::MarkerLayout, 2> layouts{cone_layout(), cylinder_layout()};
  ObjectsRegistration reg(pair, layouts);
  for (int f = 0; f < 3; ++f) {
    const auto poses = side_by_side(f);
    // Only the cylinder is in view: the cone's layout must not be read into its rings.
    const auto img = test::render_objects(pair, std::span(poses).subspan(1), std::span(layouts).subspan(1), tex);
    const auto e = reg.process(img.left, img.right);
    EXPECT_FALSE(reg.windowed()) << "the cone is lost: the whole frame is searched";
    EXPECT_NE(e[0].status, PoseStatus::ok) << "frame " << f;
    EXPECT_TRUE(reg.markers_used(0).empty());
    ASSERT_EQ(e[1].status, PoseStatus::ok) << "frame " << f;
    EXPECT_LT(test::marker_position_error_mm(layouts[1], poses[1], e[1].pose), 0.5);
    expect_own_rings(reg, 1, pair, layouts[1], poses[1]);
  }
  // It comes into view: found from scratch while the cylinder tracks.
  const auto poses = side_by_side(3);
  const auto img = test::render_objects(pair, poses, layouts, tex);
  const auto e = reg.process(img.left, img.right);
  ASSERT_EQ(e[0].status, PoseStatus::ok);
  EXPECT_FALSE(e[0].tracked);
  EXPECT_TRUE(e[1].tracked);
  EXPECT_LT(test::marker_position_error_mm(layouts[0], poses[0], e[0].pose), 0.5);
  expect_own_rings(reg, 0, pair, layouts[0], poses[0]);
}

TEST(ObjectsRegistration, RingsTwoLayoutsExplainEquallyWellAreNobodys) {
  // Two objects printed with the same layout cannot be told apart from scratch:
  // one cone in view is either, so neither gets a pose (a wrong assignment would
  // put one object's projection on the other).
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  const std::array<markers::MarkerLayout, 2> same{cone_layout(), cone_layout()};
  ObjectsRegistration reg(pair, same);
  const auto poses = side_by_side(0);
  const auto img = test::render_objects(pair, std::span(poses).first(1), std::span(same).first(1), tex);
  const auto e = reg.process(img.left, img.right);
  EXPECT_EQ(e[0].status, PoseStatus::ambiguous);
  EXPECT_EQ(e[1].status, PoseStatus::ambiguous);
  // The same frame with one layout: the cone is found, so the refusal above was the rivalry's.
  ObjectsRegistration one(pair, std::span(same).first(1));
  EXPECT_EQ(one.process(img.left, img.right)[0].status, PoseStatus::ok);
}

TEST(ObjectsRegistration, OneObjectAgreesWithTheOneObjectTracker) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  ObjectsRegistration reg(pair, std::span(&cone_layout(), 1));
  Registration single(pair, cone_layout(), {});
  for (int f = 0; f < 3; ++f) {
    const auto pose = side_by_side(f)[0];
    const auto img = test::render(pair, pose, cone_layout(), tex);
    const PoseEstimate a = reg.process(img.left, img.right)[0];
    const PoseEstimate& b = single.process(img.left, img.right);
    ASSERT_EQ(a.status, PoseStatus::ok);
    ASSERT_EQ(b.status, PoseStatus::ok);
    // Two estimates from the same detections of the same rings: they differ by the
    // detector's window versus corner-stage centres (0.04 px, markers README),
    // far under 0.1 mm at 500 mm.
    EXPECT_LT(test::marker_position_error_mm(cone_layout(), a.pose, b.pose), 0.1);
  }
}

}  // namespace
}  // namespace fabmark::registration
