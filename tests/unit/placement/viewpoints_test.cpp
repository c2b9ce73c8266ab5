// SPDX-License-Identifier: MIT
#include "app/placement/viewpoints.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "app/rig/virtual_world.hpp"

namespace fabmark::placement {
namespace {

TEST(Viewpoints, CoverTheWorkingVolumeAndOrientationsAsDocumented) {
  const auto rig = rig::VirtualWorld::paper_default();
  const Eigen::Vector3d centre(0, 0, 50);
  ViewpointConfig config;
  const auto views = make_viewpoints(rig.ir, rig.working_centre_left, centre, config);
  ASSERT_EQ(views.size(), 240u);
  const Eigen::Matrix3d G = working_axes(rig.ir, rig.working_centre_left);
  double el_min = 10, el_max = -10, az_min = 10, az_max = -10;
  for (const auto& v : views) {
    const Eigen::Matrix3d& R = v.model_to_left.R;
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-9);
    EXPECT_NEAR(R.determinant(), 1, 1e-9);
    // The object's centre lands inside the paper's 150 x 150 x 100 mm volume.
    const Eigen::Vector3d at = G.transpose() * (v.model_to_left.apply(centre) - rig.working_centre_left);
    EXPECT_GE(at.x(), -75 - 1e-9);
    EXPECT_LE(at.x(), 75 + 1e-9);
    EXPECT_GE(at.z(), -25 - 1e-9);
    EXPECT_LE(at.z(), 75 + 1e-9);
    // The rig sits in the stated direction: the model-frame direction to the
    // left camera's working centre agrees with (azimuth, elevation).
    const Eigen::Vector3d to_rig_model = -(R.transpose() * G.col(2));
    EXPECT_NEAR(std::asin(to_rig_model.z()), v.elevation_rad, 1e-9);
    EXPECT_NEAR(std::atan2(to_rig_model.y(), to_rig_model.x()), v.azimuth_rad, 1e-9);
    EXPECT_LE(std::abs(v.roll_rad), config.roll_max_rad + 1e-12);
    el_min = std::min(el_min, v.elevation_rad), el_max = std::max(el_max, v.elevation_rad);
    az_min = std::min(az_min, v.azimuth_rad), az_max = std::max(az_max, v.azimuth_rad);
  }
  // The set spans the band and the full circle.
  EXPECT_LT(el_min, config.elevation_min_rad + 0.02);
  EXPECT_GT(el_max, config.elevation_max_rad - 0.02);
  EXPECT_LT(az_min, -std::numbers::pi + 0.1);
  EXPECT_GT(az_max, std::numbers::pi - 0.1);
  // Deterministic.
  const auto again = make_viewpoints(rig.ir, rig.working_centre_left, centre, config);
  EXPECT_EQ((again[17].model_to_left.R - views[17].model_to_left.R).norm(), 0);
}

}  // namespace
}  // namespace fabmark::placement
