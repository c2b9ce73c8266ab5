// SPDX-License-Identifier: MIT
#include "app/sim/virtual_rig.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "app/geometry/primitives.hpp"
#include "app/sim/default_scene.hpp"

namespace fabmark::sim {
namespace {

// One marker in the middle of a flat plate's top face (z = 0, normal +z).
render::SceneObject plate_with_marker(double size_mm, markers::Appearance appearance = markers::Appearance::naive) {
  markers::MarkerLayout layout;
  markers::MarkerPlacement m;
  m.centre = Eigen::Vector3d::Zero();
  m.normal = Eigen::Vector3d::UnitZ();
  m.tangent = Eigen::Vector3d(1, 1, 0).normalized();  // 45 degrees: the checker edges are not pixel-aligned
  m.size = size_mm;
  layout.markers.push_back(m);
  layout.mesh = "plate";
  return render::SceneObject(geometry::make_plate(120, 120, 3), layout, appearance);
}

rig::VirtualWorld noise_free_rig() {
  rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  rig.ir_sensor.read_noise = 0;
  rig.ir_sensor.shot_noise = 0;
  rig.ir_sensor.bits = 10;  // finer quantisation for the sub-pixel measure
  return rig;
}

// Independent sub-pixel measure of a checker corner: the corner of a (blurred,
// area-sampled) checker is a centre of point symmetry, I(c + d) = I(c - d), so c
// minimises the asymmetry over a small disk; found by a coarse-to-fine grid
// search with bilinear interpolation. It shares nothing with the renderer.
double bilinear(const cv::Mat& f, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double wx = x - x0, wy = y - y0;
  return (f.at<double>(y0, x0) * (1 - wx) + f.at<double>(y0, x0 + 1) * wx) * (1 - wy) +
         (f.at<double>(y0 + 1, x0) * (1 - wx) + f.at<double>(y0 + 1, x0 + 1) * wx) * wy;
}

Eigen::Vector2d symmetry_centre(const cv::Mat& image, Eigen::Vector2d start) {
  cv::Mat f;
  image.convertTo(f, CV_64F);
  Eigen::Vector2d best = start;
  for (const double step : {0.05, 0.005, 0.0005}) {
    const Eigen::Vector2d centre = best;
    double best_cost = 1e300;
    for (int iy = -20; iy <= 20; ++iy) {
      for (int ix = -20; ix <= 20; ++ix) {
        const Eigen::Vector2d c = centre + step * Eigen::Vector2d(ix, iy);
        double cost = 0;
        for (int dy = -5; dy <= 5; ++dy) {
          for (int dx = -5; dx <= 5; ++dx) {
            if (dx * dx + dy * dy > 25) continue;
            const double e = bilinear(f, c.x() + dx, c.y() + dy) - bilinear(f, c.x() - dx, c.y() - dy);
            cost += e * e;
          }
        }
        if (cost < best_cost) {
          best_cost = cost;
          best = c;
        }
      }
    }
  }
  return best;
}

TEST(VirtualRig, MarkerCentreLiesOnItsAnalyticProjectionInBothCameras) {
  // Uniform light: an illumination gradient across the marker moves the saddle of
  // the intensity (a physical effect the detector must live with), not the
  // rendered geometry this test checks.
  rig::VirtualWorld desc = noise_free_rig();
  desc.ir_sources.clear();
  desc.ir_ambient = 0.8;
  VirtualRig rig(desc, plate_with_marker(14));
  // Plate tilted 25 degrees about x and 15 about y, off-centre: perspective and
  // distortion both act on the marker.
  geometry::RigidTransform pose;
  pose.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.436, 0.262, 0)) *
           geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI, 0, 0));  // plate faces the cameras
  pose.t = Eigen::Vector3d(40, -30, 480);
  rig.set_pose(pose);
  GroundTruth truth;
  rig.truth(truth);
  ASSERT_TRUE(truth.markers[0].left_visible);
  ASSERT_TRUE(truth.markers[0].right_visible);
  cv::Mat left, right;
  rig.render_ir_pair(true, 1, left, right);
  const Eigen::Vector2d found_l = symmetry_centre(left, truth.markers[0].left_px);
  const Eigen::Vector2d found_r = symmetry_centre(right, truth.markers[0].right_px);
  EXPECT_LT((found_l - truth.markers[0].left_px).norm(), 0.05) << found_l.transpose();
  EXPECT_LT((found_r - truth.markers[0].right_px).norm(), 0.05) << found_r.transpose();
  // The marker is dark where the geometry says so: ring pixels are ~0.3 of the plate.
  const cv::Mat f = left;
  EXPECT_GT(f.at<std::uint16_t>(static_cast<int>(truth.markers[0].left_px.y()) + 60,
                                static_cast<int>(truth.markers[0].left_px.x())),
            400);
}

TEST(VirtualRig, StrobeOffGivesADarkFrame) {
  VirtualRig rig(rig::VirtualWorld::paper_default(), plate_with_marker(14));
  geometry::RigidTransform pose;
  pose.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI, 0, 0));
  pose.t = Eigen::Vector3d(0, 0, 500);
  rig.set_pose(pose);
  GroundTruth truth;
  rig.truth(truth);
  cv::Mat lit, dark, unused;
  rig.render_ir_pair(true, 3, lit, unused);
  rig.render_ir_pair(false, 3, dark, unused);
  // A patch of bare plate beside the marker.
  const cv::Rect patch(static_cast<int>(truth.markers[0].left_px.x()) + 80,
                       static_cast<int>(truth.markers[0].left_px.y()) - 10, 20, 20);
  const double mean_lit = cv::mean(lit(patch))[0], mean_dark = cv::mean(dark(patch))[0];
  EXPECT_GT(mean_lit, 8 * mean_dark);
  EXPECT_LT(mean_dark, 0.05 * 255);  // ambient IR only
}

TEST(VirtualRig, IlluminationFallsOffWithDistanceFromTheSources) {
  VirtualRig rig(noise_free_rig(), plate_with_marker(14));
  geometry::RigidTransform pose;
  pose.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI, 0, 0));
  pose.t = Eigen::Vector3d(0, 0, 450);
  rig.set_pose(pose);
  cv::Mat near_img, far_img, unused;
  rig.render_ir_pair(true, 0, near_img, unused);
  pose.t = Eigen::Vector3d(0, 0, 650);
  rig.set_pose(pose);
  rig.render_ir_pair(true, 0, far_img, unused);
  const double n = near_img.at<std::uint16_t>(480, 560), f = far_img.at<std::uint16_t>(480, 560);
  EXPECT_GT(n / f, 1.5);  // roughly (650/450)^2 = 2.1 for the direct term
  EXPECT_LT(n / f, 2.4);
}

TEST(VirtualRig, SameSeedSameImageOtherSeedOtherNoise) {
  const auto cone = geometry::make_cone();
  VirtualRig rig(rig::VirtualWorld::paper_default(),
                 render::SceneObject(cone, cone_test_layout(cone), markers::Appearance::naive));
  cv::Mat a, b, c, unused;
  rig.render_ir_pair(true, 7, a, unused);
  rig.render_ir_pair(true, 7, b, unused);
  rig.render_ir_pair(true, 8, c, unused);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
}

TEST(VirtualRig, GroundTruthSeesFrontMarkersAndNotBackOnes) {
  const auto cone = geometry::make_cone();
  VirtualRig rig(rig::VirtualWorld::paper_default(),
                 render::SceneObject(cone, cone_test_layout(cone), markers::Appearance::naive));
  geometry::RigidTransform pose;
  // Apex towards the cameras' up (-y), base away: the cone lies on its side.
  pose.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI / 2, 0, 0));
  pose.t = Eigen::Vector3d(0, 0, 500);
  rig.set_pose(pose);
  GroundTruth truth;
  rig.truth(truth);
  int visible = 0, hidden = 0;
  for (std::size_t m = 0; m < truth.markers.size(); ++m) {
    const Eigen::Vector3d n = pose.R * cone_test_layout(cone).markers[m].normal;
    if (truth.markers[m].left_visible) {
      ++visible;
      EXPECT_LT(n.dot(truth.markers[m].centre_left), 0);
    } else {
      ++hidden;
    }
  }
  EXPECT_GE(visible, 5);
  EXPECT_GE(hidden, 5);
}

}  // namespace
}  // namespace fabmark::sim
