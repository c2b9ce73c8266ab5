// SPDX-License-Identifier: MIT
// The hand in the way (app/sim/occluder.hpp): the capsule's ray test against the
// geometry of a cylinder and a sphere worked by hand, and the occluder in the
// virtual rig: the markers behind it lost to the IR cameras, the pixels it covers
// marked as the occluder at its own distance, and the RGB camera seeing skin lit
// by the projector where the object was.
#include "app/sim/occluder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "app/sim/rgb_capture.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::sim {
namespace {

Capsule upright(float x, float z, float radius) {
  Capsule c;
  c.a = Eigen::Vector3f(x, -50, z);
  c.b = Eigen::Vector3f(x, 50, z);
  c.radius = radius;
  return c;
}

TEST(Capsule, ARayMeetsTheBodyAnEndSphereOrNothing) {
  const Capsule c = upright(0, 300, 20);
  const Eigen::Vector3f o = Eigen::Vector3f::Zero();
  // Straight at the axis: the body, one radius before it.
  const auto body = c.intersect(o, Eigen::Vector3f::UnitZ());
  ASSERT_TRUE(body.has_value());
  EXPECT_NEAR(*body, 280.f, 1e-3f);
  EXPECT_LT((c.normal_at(*body * Eigen::Vector3f::UnitZ()) - Eigen::Vector3f(0, 0, -1)).norm(), 1e-5f);
  // Past the axis's end (y = 60 at the axis's depth, 10 beyond b): the sphere about
  // b, where |o + t d - b| = r, t = d.b - sqrt(r^2 - |b - (d.b) d|^2).
  const Eigen::Vector3f d = Eigen::Vector3f(0, 60, 300).normalized();
  const float along = d.dot(c.b);
  const float off2 = (c.b - along * d).squaredNorm();
  const auto cap = c.intersect(o, d);
  ASSERT_TRUE(cap.has_value());
  EXPECT_NEAR(*cap, along - std::sqrt(20.f * 20.f - off2), 1e-3f);
  EXPECT_NEAR((*cap * d - c.b).norm(), 20.f, 1e-3f);
  // 100 mm to the side at its depth, and away from it: nothing.
  EXPECT_FALSE(c.intersect(o, Eigen::Vector3f(100, 0, 300).normalized()).has_value());
  EXPECT_FALSE(c.intersect(o, -Eigen::Vector3f::UnitZ()).has_value());
  // From inside the capsule nothing is seen of it (a camera is never inside the hand).
  EXPECT_FALSE(c.intersect(Eigen::Vector3f(0, 0, 300), Eigen::Vector3f::UnitZ()).has_value());
}

TEST(Occluder, ItSweepsAboutItsPlaceOverItsPeriod) {
  Occluder o;
  o.from_left = Eigen::Vector3d(0, -100, 300);
  o.to_left = Eigen::Vector3d(0, 100, 300);
  o.sweep_mm = Eigen::Vector3d(50, 0, 0);
  o.period_s = 4;
  EXPECT_NEAR(o.at(0, {}).a.x(), 0.f, 1e-5f);
  EXPECT_NEAR(o.at(1, {}).a.x(), 50.f, 1e-4f);  // a quarter period: the amplitude
  EXPECT_NEAR(o.at(3, {}).b.x(), -50.f, 1e-4f);
}

class OccludedCone : public ::testing::Test {
 protected:
  void SetUp() override {
    auto scene = default_scene(world_);
    ASSERT_TRUE(scene.is_ok()) << scene.status().c_str();
    scene_ = std::move(*scene);
  }
  rig::VirtualWorld world_ = rig::VirtualWorld::paper_default();
  Scene scene_;
};

TEST_F(OccludedCone, TheHandHidesTheMarkersBehindItAndIsDrawnAtItsOwnDistance) {
  VirtualRig rig(world_, render::SceneObject(scene_.mesh, scene_.layout, scene_.appearance));
  rig.set_pose(scene_.trajectory.centre);
  GroundTruth clear;
  rig.truth(clear);
  // A marker both cameras see, and 150 mm in front of it on IR-left's ray to it,
  // an upright finger-thick capsule (10 mm).
  std::size_t hidden = clear.markers.size();
  for (std::size_t m = 0; m < clear.markers.size() && hidden == clear.markers.size(); ++m)
    if (clear.markers[m].left_visible && clear.markers[m].right_visible) hidden = m;
  ASSERT_LT(hidden, clear.markers.size());
  const Eigen::Vector3d c = clear.markers[hidden].centre_left;
  const Eigen::Vector3d p = c * (c.z() - 150) / c.z();
  Occluder finger;
  finger.from_left = p - Eigen::Vector3d(0, 200, 0);
  finger.to_left = p + Eigen::Vector3d(0, 5, 0);
  finger.radius_mm = 10;
  rig.set_occluder(finger);
  GroundTruth occluded;
  rig.truth(occluded);
  EXPECT_FALSE(occluded.markers[hidden].left_visible);
  int still_seen = 0;
  for (std::size_t m = 0; m < occluded.markers.size(); ++m)
    still_seen += occluded.markers[m].left_visible && occluded.markers[m].right_visible ? 1 : 0;
  EXPECT_GT(still_seen, 0);  // a finger hides some markers, not all
  // The pixel on the ray: the occluder, where the ray enters the cylinder about
  // the upright axis it meets at p: r / |d_perp| before p along the unit ray d,
  // d_perp its part across the axis. The pixel's centre is within half a pixel of
  // the ray, a few hundredths of a millimetre at 350 mm; 0.5 mm allows for it.
  const auto px = world_.ir.left.project(p);
  ASSERT_TRUE(px.has_value());
  const render::SurfaceBuffer& view = rig.surface(CameraId::ir_left);
  const std::size_t i = static_cast<std::size_t>(std::lround(px->y())) * static_cast<std::size_t>(view.width) +
                        static_cast<std::size_t>(std::lround(px->x()));
  EXPECT_EQ(view.triangle[i], render::kOccluderTriangle);
  EXPECT_FALSE(view.covered(i));
  EXPECT_TRUE(view.seen(i));
  const Eigen::Vector3d d = p.normalized();
  EXPECT_NEAR(view.distance[i], p.norm() - 10 / std::hypot(d.x(), d.z()), 0.5);
  EXPECT_FLOAT_EQ(view.albedo_ir[i], finger.albedo_ir);
  // Taken away, the marker is back.
  rig.set_occluder(std::nullopt);
  GroundTruth again;
  rig.truth(again);
  EXPECT_TRUE(again.markers[hidden].left_visible);
}

TEST_F(OccludedCone, TheRgbCameraSeesSkinLitByTheProjectorWhereTheObjectWas) {
  // The effect-free world with the sensor's noise off: what changes at the pixel
  // is the reflectance alone (and the hand's nearer distance, which scales the
  // three channels alike). Skin's R > G > B survives the colour mixing V of the
  // paper's rig, whose off-diagonal terms are small against its diagonal.
  const rig::VirtualWorld world = rig::VirtualWorld::paper_default().effect_free();
  VirtualRig rig(world, render::SceneObject(scene_.mesh, scene_.layout, scene_.appearance));
  rig.set_pose(scene_.trajectory.centre);
  const Eigen::Vector3d centre = scene_.trajectory.centre.apply(scene_.mesh.bounds().centre().cast<double>());
  const Eigen::Vector3d p = centre * (centre.z() - 150) / centre.z();  // on IR-left's ray to the object's centre
  auto capture = RgbCapture::create(world, 3);
  ASSERT_TRUE(capture.is_ok()) << capture.status().c_str();
  capture->set_noise(false);
  const cv::Mat white(world.projector.height, world.projector.width, CV_8UC3, cv::Scalar::all(200));
  cv::Mat before(world.rgb.height, world.rgb.width, CV_8UC3), after = before.clone();
  RgbCaptureStats stats;
  ASSERT_TRUE(capture->capture(rig.surface(CameraId::rgb), Eigen::Vector3f::Ones(), white, before, stats).is_ok());
  const int object_pixels = stats.surface_pixels;
  Occluder hand;
  hand.from_left = p - Eigen::Vector3d(0, 300, 0);
  hand.to_left = p;
  hand.radius_mm = 20;
  rig.set_occluder(hand);
  ASSERT_TRUE(capture->capture(rig.surface(CameraId::rgb), Eigen::Vector3f::Ones(), white, after, stats).is_ok());
  EXPECT_LT(stats.surface_pixels, object_pixels);  // the object pixels the hand covers are not the object's
  const auto px = world.rgb.project(world.rgb_from_left.apply(p));
  ASSERT_TRUE(px.has_value());
  const cv::Vec3b skin =
      after.at<cv::Vec3b>(static_cast<int>(std::lround(px->y())), static_cast<int>(std::lround(px->x())));
  EXPECT_GT(skin[0], skin[1]);
  EXPECT_GT(skin[1], skin[2]);
  EXPECT_GT(skin[2], 0);  // lit: the projector's light falls on the hand
}

}  // namespace
}  // namespace fabmark::sim
