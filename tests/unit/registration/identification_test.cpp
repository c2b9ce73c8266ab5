// SPDX-License-Identifier: MIT
// Identification by inter-marker distances on point sets: permutations, spurious
// and missing points, three markers, and a symmetric layout that must be ambiguous.
#include "app/registration/identification.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "app/geometry/primitives.hpp"
#include "app/markers/spread.hpp"

namespace fabmark::registration {
namespace {

const markers::MarkerLayout& cone_layout() {
  static const markers::MarkerLayout layout = *markers::spread_markers(geometry::make_cone(), "cone", {});
  return layout;
}

// These point sets take markers from all around the object, its far side included,
// which no camera would see: identification by distances alone. The facing check
// has its own test (ThePoseMustTurnTheMarkersTowardsTheCamera).
IdentificationConfig distances_only() {
  IdentificationConfig c;
  c.max_view_angle_deg = 180;
  return c;
}

geometry::RigidTransform some_pose(int k) {
  return {geometry::rotation_from_axis_angle(Eigen::Vector3d(0.3 * k, 1.0 - 0.2 * k, 0.5) * 0.9),
          Eigen::Vector3d(10.0 * k, -20, 500)};
}

struct Scene {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> truth;  // model index per point, -1 for spurious
};

Scene make_scene(const markers::MarkerLayout& layout, const geometry::RigidTransform& pose, int first, int count,
                 int spurious, unsigned seed, double noise_mm = 0.1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_mm);
  std::uniform_real_distribution<double> box(-60, 60);
  Scene s;
  for (int k = 0; k < count; ++k) {
    const int i = (first + k) % static_cast<int>(layout.markers.size());
    s.points.push_back(pose.apply(layout.markers[static_cast<std::size_t>(i)].centre) +
                       Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    s.truth.push_back(i);
  }
  for (int k = 0; k < spurious; ++k) {
    s.points.push_back(pose.t + Eigen::Vector3d(box(rng), box(rng), box(rng)));
    s.truth.push_back(-1);
  }
  std::vector<std::size_t> order(s.points.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  Scene shuffled;
  for (auto o : order) shuffled.points.push_back(s.points[o]), shuffled.truth.push_back(s.truth[o]);
  return shuffled;
}

void expect_correct(MarkerIdentifier& id, const Scene& s, const geometry::RigidTransform& pose, int expected) {
  const Identification r = id.identify(s.points);
  ASSERT_EQ(r.status, IdentificationStatus::identified) << to_string(r.status);
  EXPECT_EQ(r.markers, expected);
  const auto a = id.assignment();
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    if (a[k] >= 0) {
      EXPECT_EQ(a[k], s.truth[k]) << "point " << k;
    }
  }
  EXPECT_LT(r.pose.rotation_angle_to(pose), 0.01);
  EXPECT_LT((r.pose.t - pose.t).norm(), 1.0);  // mm
}

TEST(Identification, EveryPermutationOfEightMarkers) {
  MarkerIdentifier id(cone_layout(), distances_only());
  for (unsigned seed = 0; seed < 10; ++seed) {
    const auto pose = some_pose(static_cast<int>(seed % 4));
    const Scene s = make_scene(cone_layout(), pose, static_cast<int>(seed), 8, 0, seed);
    expect_correct(id, s, pose, 8);
  }
}

TEST(Identification, TwoSpuriousAndThreeMissing) {
  MarkerIdentifier id(cone_layout(), distances_only());
  for (unsigned seed = 0; seed < 10; ++seed) {
    const auto pose = some_pose(static_cast<int>(seed % 4));
    // 9 visible, 3 of them missing -> 6 true points, plus 2 spurious.
    const Scene s = make_scene(cone_layout(), pose, static_cast<int>(2 * seed), 6, 2, 100 + seed);
    expect_correct(id, s, pose, 6);
  }
}

TEST(Identification, ThreeMarkersAreEnough) {
  MarkerIdentifier id(cone_layout(), distances_only());
  int identified = 0, wrong = 0;
  for (unsigned seed = 0; seed < 17; ++seed) {
    const auto pose = some_pose(1);
    const Scene s = make_scene(cone_layout(), pose, static_cast<int>(seed), 3, 0, 200 + seed, 0.05);
    const Identification r = id.identify(s.points);
    if (r.status != IdentificationStatus::identified) continue;
    ++identified;
    for (std::size_t k = 0; k < s.points.size(); ++k) wrong += id.assignment()[k] != s.truth[k] ? 1 : 0;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(identified, 10);  // of 17; the rest are honestly ambiguous triangles
}

TEST(Identification, SymmetricLayoutIsAmbiguous) {
  // Six markers on a regular hexagon: every rotation by 60 degrees fits equally.
  markers::MarkerLayout hex;
  hex.mesh = "hexagon";
  for (int k = 0; k < 6; ++k) {
    markers::MarkerPlacement m;
    m.centre = {40 * std::cos(k * std::numbers::pi / 3), 40 * std::sin(k * std::numbers::pi / 3), 0};
    hex.markers.push_back(m);
  }
  hex.compute_distances();
  MarkerIdentifier id(hex, distances_only());
  const auto pose = some_pose(2);
  const Scene s = make_scene(hex, pose, 0, 6, 0, 7, 0.05);
  EXPECT_EQ(id.identify(s.points).status, IdentificationStatus::ambiguous);
  // Four of them (a trapezoid) still have a mirror twin: ambiguous too.
  const Scene four = make_scene(hex, pose, 0, 4, 0, 8, 0.05);
  EXPECT_EQ(id.identify(four.points).status, IdentificationStatus::ambiguous);
}

// Three markers on a plate in an isosceles triangle: its distances also fit the
// triangle mirrored about its axis, and a flat triangle's mirror image is a proper
// rotation (the plate turned over), so distances alone cannot choose. Turned over,
// the markers would face away from the camera that sees them: that answer is
// refused, and the true one is left.
TEST(Identification, ThePoseMustTurnTheMarkersTowardsTheCamera) {
  markers::MarkerLayout plate;
  plate.mesh = "plate";
  for (const auto& c : {Eigen::Vector3d(-30, 0, 0), Eigen::Vector3d(30, 0, 0), Eigen::Vector3d(0, 45, 0)}) {
    markers::MarkerPlacement m;
    m.centre = c;  // normal +z
    plate.markers.push_back(m);
  }
  plate.compute_distances();
  // Model +z towards the camera, tilted 30 degrees, 500 mm ahead.
  const geometry::RigidTransform pose{
      geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi - 0.5, 0.2, 0)), Eigen::Vector3d(0, 0, 500)};
  const Scene s = make_scene(plate, pose, 0, 3, 0, 11, 0.05);
  MarkerIdentifier blind(plate, distances_only());
  EXPECT_EQ(blind.identify(s.points).status, IdentificationStatus::ambiguous);
  MarkerIdentifier id(plate, {});
  expect_correct(id, s, pose, 3);
}

TEST(Identification, TooFewPointsIsNotFound) {
  MarkerIdentifier id(cone_layout(), distances_only());
  const Scene s = make_scene(cone_layout(), some_pose(0), 0, 2, 0, 1);
  EXPECT_EQ(id.identify(s.points).status, IdentificationStatus::not_found);
}

}  // namespace
}  // namespace fabmark::registration
