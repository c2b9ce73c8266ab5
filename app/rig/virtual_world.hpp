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
#include "app/markers/print_model.hpp"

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
  // Depth of field (sim/projector_defocus.hpp): the projector lens's aperture
  // diameter (0: every depth as sharp as at the focal plane) and the distance it is
  // focused at along its axis (0: reference_distance_mm, where it was set up).
  double projector_aperture_mm = 0.0;
  double projector_focus_mm = 0.0;
  // Room light is not uniform: the fraction u of E that comes from the ceiling, a
  // uniform upper hemisphere whose irradiance on a surface of normal n is
  // proportional to (1 + n.up) / 2 (the hemisphere, or "sky", law). E holds for a
  // surface facing the RGB camera: E(n) = E ((1 - u) + u (1 + n.up) / (1 + n_0.up)).
  double ambient_sky_fraction = 0.0;
};

// Natural vignetting: a lens passes light at angle theta off its axis as cos^4(theta)
// of the on-axis light (the cos^4 law: cos for the aperture's foreshortening, cos^2
// for the longer path, cos for the tilted image plane). Strength s scales the loss:
// 0 none, 1 the law, above 1 a lens that also clips the beam (mechanical vignetting).
struct Vignetting {
  double projector = 0.0;
  double rgb = 0.0;
  double ir = 0.0;
  [[nodiscard]] static double factor(double cos_theta, double strength) noexcept {
    const double c2 = cos_theta * cos_theta;
    return 1 - strength * (1 - c2 * c2);
  }
};

// The printed surface's gloss: PLA is a dielectric, so besides its diffuse colour
// it reflects a white specular lobe. Normalised Blinn-Phong: relative to a white
// Lambertian reflector (albedo 1, radiance E/pi) the lobe's radiance is
//   F0 (e + 8) / 8 (n.h)^e   times the same irradiance,
// with F0 = ((n - 1) / (n + 1))^2 the Fresnel reflectance at normal incidence and h
// the half-vector between the directions to the light and to the camera.
struct Gloss {
  double fresnel_f0 = 0.0;  // 0: matte
  double exponent = 20.0;   // e
  [[nodiscard]] double lobe(double n_dot_h) const noexcept;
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
  // What real optics and prints add (app/sim/README.md): fall-off, gloss, the printer.
  Vignetting vignetting;
  Gloss gloss;
  markers::PrintModel print;  // the virtual object's printer; the appliance assumes the nominal print
  // How long an IR exposure integrates the moving object (strobed: the pulse width).
  // 0: the object stands still during it.
  double ir_exposure_ms = 0.0;
  // The working volume's centre (paper Fig. 7: cell 5, 500 mm from the cameras).
  Eigen::Vector3d working_centre_left = Eigen::Vector3d(0, 0, 500);

  // The built-in world: the paper's rig with every effect of app/sim/README.md on.
  static VirtualWorld paper_default();
  // This world with those effects off (linear projector, no fall-off, defocus,
  // gloss, sky light, printer or motion blur): for tests of something the effects
  // do not bear on.
  [[nodiscard]] VirtualWorld effect_free() const;
};

}  // namespace fabmark::rig
