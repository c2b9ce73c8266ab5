// SPDX-License-Identifier: MIT
// Moreno-Taubin local homographies on a decoded map with a known truth: a plane
// seen by the camera and lit by the projector is one homography between them,
// so every corner must land where that homography sends it.
#include "app/calibration/projector_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fabmark::calibration {
namespace {

Eigen::Vector2d apply(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1);
  return q.head<2>() / q.z();
}

// The map a perfect decoder gives for a plane: each camera pixel gets the
// projector pixel (rounded, as Gray code has integer codes) of H applied to it.
compensation::PixelMap plane_map(const Eigen::Matrix3d& h, int cw, int ch, int pw, int ph) {
  compensation::PixelMap m;
  m.camera_width = cw;
  m.camera_height = ch;
  m.projector_width = pw;
  m.projector_height = ph;
  m.projector_of_camera.assign(static_cast<std::size_t>(cw) * ch, -1);
  for (int y = 0; y < ch; ++y) {
    for (int x = 0; x < cw; ++x) {
      const Eigen::Vector2d p = apply(h, Eigen::Vector2d(x, y));
      const long px = std::lround(p.x()), py = std::lround(p.y());
      if (px < 0 || py < 0 || px >= pw || py >= ph) continue;
      m.projector_of_camera[static_cast<std::size_t>(y) * cw + x] = static_cast<std::int32_t>(py * pw + px);
    }
  }
  return m;
}

Eigen::Matrix3d perspective() {
  Eigen::Matrix3d h;
  h << 0.78, 0.05, 40.0, -0.03, 0.81, 25.0, 2e-5, -1e-5, 1.0;
  return h;
}

TEST(ProjectorCorners, LocalHomographiesCarryCornersToTheProjector) {
  const Eigen::Matrix3d h = perspective();
  const auto map = plane_map(h, 640, 480, 512, 400);
  BoardCorners corners;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 5; ++i) corners.emplace_back(150.3 + 70.1 * i, 120.7 + 66.6 * j);
  auto pc = corners_in_projector(corners, map, {}, "plane");
  ASSERT_TRUE(pc.is_ok()) << pc.status().message();
  ASSERT_EQ(pc->projector.size(), corners.size());
  for (std::size_t k = 0; k < corners.size(); ++k) {
    // Codes are whole projector pixels: quantisation error uniform in +-0.5 px
    // (SD 0.29) averaged over ~2000 pixels of a 47 x 47 window leaves a few
    // hundredths of a pixel; 0.05 px is about three standard errors.
    EXPECT_LT((pc->projector[k] - apply(h, corners[k])).norm(), 0.05) << k;
  }
  // The inliers scatter by the rounding alone: RMS of a 2-D uniform +-0.5 px is 0.41.
  EXPECT_NEAR(pc->fit_rms_px, 0.41, 0.03);
}

TEST(ProjectorCorners, WrongCodesAroundACornerAreRefusedByTheRefit) {
  const Eigen::Matrix3d h = perspective();
  auto map = plane_map(h, 640, 480, 512, 400);
  // One in seven pixels near the corner decodes to a wrong code (a stripe-edge
  // error flips a high bit: hundreds of projector pixels away).
  const Eigen::Vector2d corner(300.2, 240.6);
  for (int y = 220; y < 260; ++y)
    for (int x = 280; x < 320; ++x)
      if ((x * 7 + y) % 7 == 0) map.projector_of_camera[static_cast<std::size_t>(y) * 640 + x] = 5;
  auto pc = corners_in_projector({corner}, map, {}, "plane");
  ASSERT_TRUE(pc.is_ok()) << pc.status().message();
  EXPECT_LT((pc->projector[0] - apply(h, corner)).norm(), 0.05);
}

TEST(ProjectorCorners, ACornerTheProjectorDoesNotReachIsNamed) {
  compensation::PixelMap map = plane_map(perspective(), 640, 480, 512, 400);
  for (int y = 0; y < 480; ++y)
    for (int x = 500; x < 640; ++x) map.projector_of_camera[static_cast<std::size_t>(y) * 640 + x] = -1;
  auto pc = corners_in_projector({{200, 200}, {560, 200}}, map, {}, "capture_3");
  ASSERT_FALSE(pc.is_ok());
  EXPECT_EQ(pc.status().code(), ErrorCode::not_found);
  EXPECT_NE(pc.status().message().find("capture_3: corner 1 at (560, 200): 0 decoded pixels"), std::string_view::npos)
      << pc.status().message();
}

TEST(ProjectorCalibration, NeedsThreePoses) {
  const std::vector<ProjectorView> two(2);
  auto c = calibrate_projector(two, {9, 7}, 1, 640, 480, 512, 400);
  ASSERT_FALSE(c.is_ok());
  EXPECT_NE(c.status().message().find("at least 3"), std::string_view::npos);
}

}  // namespace
}  // namespace fabmark::calibration
