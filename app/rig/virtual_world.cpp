// SPDX-License-Identifier: MIT
#include "app/rig/virtual_world.hpp"

#include <algorithm>
#include <cmath>

namespace fabmark::rig {
namespace {

Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}

// Rotation whose z axis points from `eye` to `target` with image-down (+y) kept
// close to world +y: the usual camera "look at".
Eigen::Matrix3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_cam;
  world_from_cam.col(0) = x;
  world_from_cam.col(1) = y;
  world_from_cam.col(2) = z;
  return world_from_cam;
}

}  // namespace

VirtualWorld VirtualWorld::paper_default() {
  VirtualWorld rig;
  // IR pair: 200 mm baseline, both axes through the working centre W, 500 mm from
  // each camera. f = 1800 px keeps the 3 x 3 x 2 grid of 50 mm cells plus a 127 mm
  // object inside both 1280 x 960 images.
  geometry::PinholeCamera ir;
  ir.width = 1280;
  ir.height = 960;
  ir.fx = ir.fy = 1800;
  ir.cx = 639.5;
  ir.cy = 479.5;
  ir.distortion = {-0.08, 0.05, 0.0, 0.0, 0.0};
  rig.ir.left = ir;
  rig.ir.right = ir;
  rig.ir.right.cx = 641.0;
  rig.ir.right.cy = 478.0;
  const double b = 200, range = 500;
  const double alpha = std::asin(b / 2 / range);
  // World frame: midpoint of the cameras at the origin, W on +z.
  const Eigen::Vector3d c_left(-b / 2, 0, 0), c_right(b / 2, 0, 0);
  const Eigen::Matrix3d world_from_left = rot_y(alpha), world_from_right = rot_y(-alpha);
  rig.ir.right_from_left.R = world_from_right.transpose() * world_from_left;
  rig.ir.right_from_left.t = world_from_right.transpose() * (c_left - c_right);
  rig.working_centre_left = Eigen::Vector3d(0, 0, range);
  const Eigen::Vector3d w_world = world_from_left * rig.working_centre_left + c_left;

  // RGB camera and projector share an optical centre (beam splitter), 1000 mm from
  // W (paper section 4.2: "approximately 1000 mm"), above and behind the IR pair.
  const Eigen::Vector3d c_rgb = w_world + Eigen::Vector3d(0, -150, -1000).normalized() * 1000.0;
  const Eigen::Matrix3d world_from_rgb = look_at(c_rgb, w_world);
  rig.rgb_from_left.R = world_from_rgb.transpose() * world_from_left;
  rig.rgb_from_left.t = world_from_rgb.transpose() * (c_left - c_rgb);
  rig.rgb.width = 1280;
  rig.rgb.height = 960;
  rig.rgb.fx = rig.rgb.fy = 3600;
  rig.rgb.cx = 639.5;
  rig.rgb.cy = 479.5;
  rig.projector.width = 1280;
  rig.projector.height = 800;
  rig.projector.fx = rig.projector.fy = 3200;
  rig.projector.cx = 639.5;
  rig.projector.cy = 399.5;

  // Two IR sources beside and above the pair so self-shadows fall behind the object
  // (section 4.1), close enough that the fall-off across the object is visible.
  for (double side : {-1.0, 1.0}) {
    IrSource s;
    const Eigen::Vector3d p_world(side * 250, -150, 50);
    s.position_left = world_from_left.transpose() * (p_world - c_left);
    s.intensity = 0.45;
    rig.ir_sources.push_back(s);
  }
  rig.ir_sensor = {8, 0.8, 0.04, 0.6};
  rig.rgb_sensor = {8, 0.6, 0.03, 0.5};
  rig.radiometry.V << 0.80, 0.06, 0.02, 0.05, 0.85, 0.07, 0.01, 0.05, 0.78;
  rig.radiometry.E = Eigen::Vector3d(0.03, 0.03, 0.035);
  rig.radiometry.reference_distance_mm = 1000;

  // What a real rig adds and the appliance's models leave out; each value's source
  // is in app/sim/README.md ("Effects of a real rig").
  rig.radiometry.projector_gamma = 2.2;                          // sRGB-like picture mode (IEC 61966-2-1's ~2.2)
  rig.radiometry.projector_black = 0.003;                        // 0.3 % of white: a ~330:1 native contrast DLP/LCD
  rig.radiometry.projector_aperture_mm = 10;                     // f = 17-20 mm at F/1.5-2 projection lens
  rig.radiometry.projector_focus_mm = 0;                         // focused at the reference distance
  rig.radiometry.ambient_sky_fraction = 0.5;                     // half the room light from the ceiling
  rig.vignetting = {1.0, 1.0, 1.0};                              // the cos^4 law in all three lenses
  rig.gloss.fresnel_f0 = 0.035;                                  // PLA, n = 1.46: ((n - 1) / (n + 1))^2
  rig.gloss.exponent = 20;                                       // rough FDM surface: Beckmann m ~ 0.3
  rig.print.dot_gain = 0.12;                                     // tone-value increase at 50 %
  rig.print.ink_density_rgb = Eigen::Vector3d(0.98, 1.0, 1.04);  // a slightly warm composite grey
  rig.print.edge_blur_s = 0.01;                                  // ~0.1 mm ink spread on a 10 mm marker
  rig.ir_exposure_ms = 2.0;                                      // hal::StrobePulse's 2 ms: the strobe is the exposure
  return rig;
}

VirtualWorld VirtualWorld::effect_free() const {
  VirtualWorld w = *this;
  w.radiometry.projector_gamma = 1;
  w.radiometry.projector_black = 0;
  w.radiometry.projector_aperture_mm = 0;
  w.radiometry.ambient_sky_fraction = 0;
  w.vignetting = Vignetting{};
  w.gloss = Gloss{};
  w.print = markers::PrintModel{};
  w.ir_exposure_ms = 0;
  return w;
}

double Gloss::lobe(double n_dot_h) const noexcept {
  if (!(fresnel_f0 > 0) || !(n_dot_h > 0)) return 0;
  return fresnel_f0 * (exponent + 8) / 8 * std::pow(std::min(n_dot_h, 1.0), exponent);
}

}  // namespace fabmark::rig
