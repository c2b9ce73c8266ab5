// SPDX-License-Identifier: MIT
#include "app/placement/viewpoints.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "app/rig/virtual_world.hpp"

namespace fabmark::placement {
namespace {

// Every viewpoint is a rotation with the object inside the paper's 150 x 150 x
// 100 mm volume and the rig in the direction (azimuth, elevation) it names, the
// roll within its bound; returns the elevations' and azimuths' extremes.
struct Extremes {
  double el_min = 10, el_max = -10, az_min = 10, az_max = -10;
};
Extremes expect_in_the_volume(const std::vector<Viewpoint>& views, const rig::VirtualWorld& rig,
                              const Eigen::Vector3d& centre, const ViewpointConfig& config) {
  const Eigen::Matrix3d G = working_axes(rig.ir, rig.working_centre_left);
  Extremes e;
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
    e.el_min = std::min(e.el_min, v.elevation_rad), e.el_max = std::max(e.el_max, v.elevation_rad);
    e.az_min = std::min(e.az_min, v.azimuth_rad), e.az_max = std::max(e.az_max, v.azimuth_rad);
  }
  return e;
}

TEST(Viewpoints, CoverTheWorkingVolumeAndOrientationsAsDocumented) {
  const auto rig = rig::VirtualWorld::paper_default();
  const Eigen::Vector3d centre(0, 0, 50);
  ViewpointConfig config;
  const auto views = make_viewpoints(rig.ir, rig.working_centre_left, centre, config);
  ASSERT_EQ(views.size(), 240u);
  const Extremes e = expect_in_the_volume(views, rig, centre, config);
  // The set spans the band and the full circle.
  EXPECT_LT(e.el_min, config.elevation_min_rad + 0.02);
  EXPECT_GT(e.el_max, config.elevation_max_rad - 0.02);
  EXPECT_LT(e.az_min, -std::numbers::pi + 0.1);
  EXPECT_GT(e.az_max, std::numbers::pi - 0.1);
  // Deterministic.
  const auto again = make_viewpoints(rig.ir, rig.working_centre_left, centre, config);
  EXPECT_EQ((again[17].model_to_left.R - views[17].model_to_left.R).norm(), 0);
}

TEST(Viewpoints, TheHeldOutSetIsAnIndependentDrawOfTheSameVolume) {
  const auto rig = rig::VirtualWorld::paper_default();
  const Eigen::Vector3d centre(0, 0, 50);
  ViewpointConfig config;
  config.count = 2000;
  const auto drawn = draw_viewpoints(rig.ir, rig.working_centre_left, centre, config, 7);
  ASSERT_EQ(drawn.size(), 2000u);
  const Extremes e = expect_in_the_volume(drawn, rig, centre, config);
  EXPECT_GE(e.el_min, config.elevation_min_rad - 1e-12);
  EXPECT_LE(e.el_max, config.elevation_max_rad + 1e-12);
  // Uniform draws: z = sin(elevation) and each offset axis have the mean of their
  // interval, within 4 standard errors (width / sqrt(12 n)) of 2000 draws.
  const double z_lo = std::sin(config.elevation_min_rad), z_hi = std::sin(config.elevation_max_rad);
  double z_mean = 0, az_mean = 0;
  Eigen::Vector3d offset_mean = Eigen::Vector3d::Zero();
  for (const auto& v : drawn) {
    z_mean += std::sin(v.elevation_rad) / 2000;
    az_mean += v.azimuth_rad / 2000;
    offset_mean += v.offset / 2000;
  }
  const double n12 = std::sqrt(12.0 * 2000);
  EXPECT_NEAR(z_mean, (z_lo + z_hi) / 2, 4 * (z_hi - z_lo) / n12);
  EXPECT_NEAR(az_mean, 0, 4 * 2 * std::numbers::pi / n12);
  for (int k = 0; k < 3; ++k) {
    const double lo = config.offset_min(k), hi = config.offset_max(k);
    EXPECT_NEAR(offset_mean(k), (lo + hi) / 2, 4 * (hi - lo) / n12) << k;
  }
  // Keyed by (seed, index): the same seed gives the same viewpoint whatever the
  // count, another seed other viewpoints, and none is one of the search's.
  ViewpointConfig few = config;
  few.count = 240;
  const auto same = draw_viewpoints(rig.ir, rig.working_centre_left, centre, few, 7);
  EXPECT_EQ((same[100].model_to_left.R - drawn[100].model_to_left.R).norm(), 0);
  EXPECT_EQ((same[100].model_to_left.t - drawn[100].model_to_left.t).norm(), 0);
  const auto other = draw_viewpoints(rig.ir, rig.working_centre_left, centre, few, 8);
  const auto searched = make_viewpoints(rig.ir, rig.working_centre_left, centre, few);
  for (std::size_t i = 0; i < static_cast<std::size_t>(few.count); ++i) {
    EXPECT_GT((other[i].model_to_left.t - same[i].model_to_left.t).norm(), 1e-6) << i;
    for (const auto& s : searched) EXPECT_GT((s.model_to_left.t - same[i].model_to_left.t).norm(), 1e-6) << i;
  }
}

}  // namespace
}  // namespace fabmark::placement
