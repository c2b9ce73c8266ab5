// SPDX-License-Identifier: MIT
// The `virtual:` section of the rig file: what the virtual rig simulates. Its
// cameras, projector, IR sources and radiometry are the simulator's truth, used to
// render and to score, never handed to the appliance (ARCHITECTURE.md: no truth on
// the estimation side). The built-in world is the paper's rig (section 4.1): two
// 1280x960 IR cameras, a 1280x960 RGB camera coaxial with a 1280x800 projector,
// two IR sources off axis.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"

namespace fabmark::rig {

struct IrSource {
  Eigen::Vector3d position_left = Eigen::Vector3d::Zero();  // in the IR-left camera frame, mm
  double intensity = 1.0;  // irradiance at 500 mm on a surface facing it, in units of full scale / albedo
};

struct SensorModel {
  int bits = 8;                // 8 or 10: quantisation
  double read_noise = 0.8;     // SD in output levels (of 2^bits - 1 full scale)
  double shot_noise = 0.04;    // SD = shot_noise * sqrt(level): photon noise
  double blur_sigma_px = 0.6;  // optical blur (Gaussian PSF)
};

struct Radiometry {
  // Paper eq. (1): C = A (V P + E), with P in [0,1] and C in [0,1] of the camera's
  // full scale, at the calibration distance; the projector's contribution scales
  // with (reference_distance / d)^2 (eq. (5)).
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();  // colour mixing, camera RGB from projector RGB
  Eigen::Vector3d E = Eigen::Vector3d::Zero();      // environment light, camera RGB
  double reference_distance_mm = 1000;              // d: where V and E hold as written
  double projector_psf_sigma_px = 0.7;              // projector blur, projector pixels
  // The projector's response: a byte v emits black + (1 - black) (v / 255)^gamma of
  // its full light. Off (1, 0) in the built-in world; a DLP or LCD projector in its
  // sRGB-like mode has gamma about 2.2 and a black of 0.1-0.5 % of white.
  double projector_gamma = 1.0;
  double projector_black = 0.0;
};

struct VirtualWorld {
  geometry::StereoPair ir;                 // left, right, right_from_left
  geometry::PinholeCamera rgb;             // the RGB camera (coaxial with the projector)
  geometry::RigidTransform rgb_from_left;  // X_rgb = R X_left + t
  geometry::PinholeCamera projector;       // same optical centre and axes as rgb
  std::vector<IrSource> ir_sources;
  double ir_ambient = 0.03;     // IR reaching the sensor with the strobe off (full scale / albedo)
  double ir_background = 0.02;  // level of pixels that see no object (far wall)
  double ir_exposure_gain = 1.0;
  SensorModel ir_sensor;
  SensorModel rgb_sensor;
  Radiometry radiometry;
  double frame_rate_hz = 60;
  // The working volume's centre (paper Fig. 7: cell 5, 500 mm from the cameras).
  Eigen::Vector3d working_centre_left = Eigen::Vector3d(0, 0, 500);

  // The built-in world.
  static VirtualWorld paper_default();
};

}  // namespace fabmark::rig
