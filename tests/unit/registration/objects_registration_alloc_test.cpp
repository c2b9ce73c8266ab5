// SPDX-License-Identifier: MIT
// Proof that tracking several objects allocates nothing once they are found: this
// binary links the process-wide allocation counter, and frames where every object
// tracks (the windowed detection, the nearest-first hand-out, the refinements)
// must leave the count at zero.
#include <gtest/gtest.h>

#include <array>
#include <numbers>

#include "app/geometry/primitives.hpp"
#include "app/markers/spread.hpp"
#include "app/registration/objects_registration.hpp"
#include "platform/allocation_counter.hpp"
#include "tests/unit/registration/scene.hpp"

namespace fabmark::registration {
namespace {

geometry::RigidTransform upright(double yaw, const Eigen::Vector3d& at) {
  const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, yaw));
  return {R, at - R * Eigen::Vector3d(0, 0, 45)};
}

TEST(ObjectsRegistrationAllocation, TrackingTwoObjectsAllocatesNothing) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  markers::SpreadConfig c;
  c.seed = 3;
  const std::array<markers::MarkerLayout, 2> layouts{
      *markers::spread_markers(geometry::make_cone(), "cone", {}),
      *markers::spread_markers(geometry::make_cylinder(35, 90, 96), "cylinder", c)};
  // Frames rendered beforehand: the chart renderer is the scene, not the tracker.
  constexpr int kFrames = 12;
  std::vector<test::StereoImages> frames;
  for (int f = 0; f < kFrames; ++f) {
    const std::array<geometry::RigidTransform, 2> poses{upright(0.3 + 0.02 * f, {-75.0 + f, 0, 500}),
                                                        upright(-0.4 - 0.02 * f, {75.0, -f * 1.0, 510})};
    frames.push_back(test::render_objects(pair, poses, layouts, tex));
  }
  ObjectsRegistration reg(pair, layouts);
  for (int f = 0; f < 2; ++f)
    reg.process(frames[static_cast<std::size_t>(f)].left, frames[static_cast<std::size_t>(f)].right);
  AllocationCounter::start();
  int tracked = 0;
  for (int f = 2; f < kFrames; ++f) {
    const auto e = reg.process(frames[static_cast<std::size_t>(f)].left, frames[static_cast<std::size_t>(f)].right);
    tracked += reg.windowed() && e[0].status == PoseStatus::ok && e[1].status == PoseStatus::ok ? 1 : 0;
  }
  const std::uint64_t allocations = AllocationCounter::stop();
  EXPECT_EQ(tracked, kFrames - 2);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace fabmark::registration
