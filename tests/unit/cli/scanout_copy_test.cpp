// SPDX-License-Identifier: MIT
// fabmarkd's scan-out copy as a PPM: the header, the channel order out of
// XRGB8888 (B, G, R, X in memory) and the line padding of a dumb buffer's pitch.
#include "app/cli/scanout_copy.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <vector>

#include "app/pipeline/crosshair_stage.hpp"
#include "tests/hil/crosshair_score.hpp"

namespace fabmark::cli {
namespace {

TEST(ScanoutPpm, IsRgbInScanOrderWithoutThePitchPadding) {
  // 2x2 pixels, 12 bytes a line (4 of them padding, which must not leak).
  std::array<std::byte, 24> xrgb{};
  auto put = [&](int x, int y, int r, int g, int b) {
    std::byte* p = xrgb.data() + y * 12 + x * 4;
    p[0] = std::byte(b), p[1] = std::byte(g), p[2] = std::byte(r), p[3] = std::byte{0xee};
  };
  put(0, 0, 1, 2, 3);
  put(1, 0, 4, 5, 6);
  put(0, 1, 7, 8, 9);
  put(1, 1, 250, 251, 252);
  for (int y = 0; y < 2; ++y)
    for (int i = 8; i < 12; ++i) xrgb[y * 12 + i] = std::byte{0x77};
  drivers::drm::DrmProjector::ScanoutCopy copy{xrgb.data(), 2, 2, 12};
  const std::string ppm = scanout_ppm(copy);
  const std::string expected = std::string("P6\n2 2\n255\n") + "\x01\x02\x03\x04\x05\x06\x07\x08\x09\xfa\xfb\xfc";
  EXPECT_EQ(ppm, expected);
}

// The HIL bench's cross-hair check on what the stage draws, through the PPM the
// daemon writes: it must pass at the true pose and fail a millimetre off.
class CrosshairCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    projector.width = 1024;
    projector.height = 768;
    projector.fx = projector.fy = 1280;
    projector.cx = 511.5;
    projector.cy = 383.5;
    layout.mesh = "test";
    // Three markers on a plane 500 mm in front of the projector, facing it,
    // 100 px and more apart (two windows of the check).
    for (const Eigen::Vector3d& c :
         {Eigen::Vector3d(-40, -20, 500), Eigen::Vector3d(30, 10, 500), Eigen::Vector3d(-10, 45, 520)}) {
      markers::MarkerPlacement m;
      m.centre = c;
      m.normal = Eigen::Vector3d(0, 0, -1);
      m.tangent = Eigen::Vector3d::UnitX();
      m.size = 12;
      layout.markers.push_back(m);
    }
    for (std::size_t i = 0; i < layout.markers.size(); ++i) {
      where.push_back(*projector.project(layout.markers[i].centre));
      ids.push_back(static_cast<int>(i));
    }
  }

  // What the stage draws for the object at `t` (model = IR-left = projector frame,
  // shifted by t), read back as the PPM fabmarkd writes, scored against `where`.
  hil::CrosshairScore drawn_at(const Eigen::Vector3d& t, bool neutral = false) {
    std::vector<std::byte> pixels(static_cast<std::size_t>(projector.width) * projector.height * 4);
    hal::BackBuffer out{pixels, projector.width, projector.height, projector.width * 4, 0};
    pipeline::CrosshairStage stage(projector, geometry::RigidTransform{}, layout);
    pipeline::PoseSample pose;
    pose.state = pipeline::TrackState::tracking;
    for (int i = 0; i < 3; ++i) pose.t[i] = t(i);
    stage.project(pose, neutral, out);
    const std::string ppm = scanout_ppm({pixels.data(), projector.width, projector.height, projector.width * 4});
    const std::size_t header = std::string("P6\n1024 768\n255\n").size();
    const auto lit = [&](int x, int y) {
      return static_cast<unsigned char>(ppm[header + (static_cast<std::size_t>(y) * projector.width + x) * 3]) > 127;
    };
    return hil::score_crosshairs(lit, projector.width, projector.height, where, ids);
  }

  geometry::PinholeCamera projector;
  markers::MarkerLayout layout;
  std::vector<Eigen::Vector2d> where;
  std::vector<int> ids;
};

TEST_F(CrosshairCheck, AtTheTruePoseOnlyTheRoundingToWholePixelsRemains) {
  const hil::CrosshairScore s = drawn_at(Eigen::Vector3d::Zero());
  EXPECT_EQ(s.scored, 3);
  EXPECT_EQ(s.missing, 0);
  // The stage draws at the nearest whole pixel: at most half a pixel per axis.
  EXPECT_LE(s.worst_px, std::sqrt(0.5) + 1e-9);
  EXPECT_LE(s.mean_px, 1.0);
}

TEST_F(CrosshairCheck, AMillimetreOffFailsTheBound) {
  // 1 mm across at 500 mm is f / 500 = 2.56 projector px (2.46 at 520 mm).
  const hil::CrosshairScore s = drawn_at(Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(s.scored, 3);
  EXPECT_GT(s.mean_px, 1.0);
  EXPECT_NEAR(s.mean_px, 2.5, 0.75);  // whole-pixel rounding: up to 0.71 px either way
}

TEST_F(CrosshairCheck, ABlackFrameIsMissingEveryCrossHair) {
  const hil::CrosshairScore s = drawn_at(Eigen::Vector3d::Zero(), true);  // neutral: the stage shows black
  EXPECT_EQ(s.scored, 0);
  EXPECT_EQ(s.missing, 3);
}

}  // namespace
}  // namespace fabmark::cli
