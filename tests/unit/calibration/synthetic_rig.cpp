// SPDX-License-Identifier: MIT
#include "synthetic_rig.hpp"

#include <cmath>

#include "board_renderer.hpp"

namespace fabmark::calibration::testing {

geometry::PinholeCamera synthetic_camera() {
  geometry::PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = 620;
  c.fy = 615;
  c.cx = 318.4;
  c.cy = 243.7;
  c.distortion = {-0.21, 0.08, 0.0012, -0.0008, 0.0};
  return c;
}

const BoardRenderer& synthetic_renderer() {
  static const BoardRenderer r(synthetic_camera(), kSyntheticBoard, kSyntheticSquare, {4, 0.7, 1.5, 7});
  return r;
}

std::vector<geometry::RigidTransform> synthetic_poses() {
  const double d = M_PI / 180;
  struct P {
    double x, y, z, rx, ry, rz;
  };
  const P poses[] = {
      {0, 0, 430, 25, 0, 0},       {-40, 20, 450, 0, 30, 0},     {40, -20, 470, -30, 0, 5}, {-30, -30, 440, 0, -35, -8},
      {20, 30, 480, 20, 25, 180},  {-20, 10, 420, -25, -20, 90}, {30, 0, 500, 35, 10, -90}, {0, -25, 400, -15, 30, 170},
      {-50, 35, 520, 30, -30, 15}, {45, 30, 460, -30, 25, -20},
  };
  std::vector<geometry::RigidTransform> out;
  for (const auto& p : poses) {
    out.push_back(board_pose(kSyntheticBoard, kSyntheticSquare, {p.x, p.y, p.z}, p.rx * d, p.ry * d, p.rz * d));
  }
  return out;
}

}  // namespace fabmark::calibration::testing
