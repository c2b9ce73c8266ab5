// SPDX-License-Identifier: MIT
// The virtual world's effects of a real rig (app/sim/README.md, "Effects of a real
// rig"), each against the physics it stands for: the cos^4 law, the thin lens's
// circle of confusion, the Blinn-Phong half-vector, the hemisphere law of room
// light, the image-space motion over an exposure, and the printer's dot gain. Each
// test turns one effect on in the effect-free world, so nothing else moves.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/core.hpp>

#include "app/geometry/primitives.hpp"
#include "app/sim/motion_blur.hpp"
#include "app/sim/projector_defocus.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::sim {
namespace {

render::SceneObject plain(geometry::TriangleMesh mesh) {
  markers::MarkerLayout layout;
  layout.mesh = "test";
  return render::SceneObject(std::move(mesh), layout, markers::Appearance::naive);
}

// Model -> IR-left for a plate whose top face (normal +z) faces `camera_from_left`'s
// camera at depth `depth_mm` on its axis, turned by `roll` about that axis.
geometry::RigidTransform facing(const geometry::RigidTransform& camera_from_left, double depth_mm, double roll = 0,
                                const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  geometry::RigidTransform in_camera;
  in_camera.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, roll)) *
                geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI, 0, 0));
  in_camera.t = Eigen::Vector3d(0, 0, depth_mm) + offset;
  return camera_from_left.inverse() * in_camera;
}

// The RGB camera's expected capture (noise off) of what `rig` sees, lit by a
// uniform projector frame of `level`.
cv::Mat capture_rgb(const rig::VirtualWorld& world, VirtualRig& rig, const cv::Mat& frame) {
  auto capture = RgbCapture::create(world, 3);
  EXPECT_TRUE(capture.is_ok());
  capture->set_noise(false);
  cv::Mat out(world.rgb.height, world.rgb.width, CV_8UC3);
  RgbCaptureStats stats;
  EXPECT_TRUE(capture->capture(rig.surface(CameraId::rgb), Eigen::Vector3f::Ones(), frame, out, stats).is_ok());
  return out;
}

cv::Mat uniform_frame(const rig::VirtualWorld& world, int level) {
  return cv::Mat(world.projector.height, world.projector.width, CV_8UC3, cv::Scalar::all(level));
}

double cos_theta(const geometry::PinholeCamera& cam, double x, double y) {
  return cam.ray(Eigen::Vector2d(x, y))->normalized().z();
}

// The effect-free paper rig with a noise-free 10-bit IR sensor without blur.
rig::VirtualWorld quiet_world() {
  rig::VirtualWorld w = rig::VirtualWorld::paper_default().effect_free();
  w.ir_sensor = {10, 0, 0, 0};
  w.rgb_sensor.blur_sigma_px = 0;
  return w;
}

TEST(WorldEffects, TheBuiltInWorldHasEveryEffectOn) {
  const rig::VirtualWorld w = rig::VirtualWorld::paper_default();
  EXPECT_NE(w.radiometry.projector_gamma, 1.0);
  EXPECT_GT(w.radiometry.projector_black, 0.0);
  EXPECT_GT(w.radiometry.projector_aperture_mm, 0.0);
  EXPECT_GT(w.radiometry.ambient_sky_fraction, 0.0);
  EXPECT_GT(w.radiometry.E.minCoeff(), 0.0);
  EXPECT_GT(w.vignetting.projector * w.vignetting.rgb * w.vignetting.ir, 0.0);
  EXPECT_GT(w.gloss.fresnel_f0, 0.0);
  EXPECT_FALSE(w.print.identity());
  EXPECT_GT(w.ir_exposure_ms, 0.0);
  EXPECT_GT(w.ir_sensor.read_noise * w.rgb_sensor.read_noise, 0.0);
  const rig::VirtualWorld off = w.effect_free();
  EXPECT_EQ(off.radiometry.projector_gamma, 1.0);
  EXPECT_EQ(off.vignetting.rgb, 0.0);
  EXPECT_TRUE(off.print.identity());
  EXPECT_EQ(off.ir_exposure_ms, 0.0);
}

// The RGB camera sees a white plate filling its view, lit by a uniform white
// frame, with and without the two lenses' vignetting. The camera pixel and the
// projector pixel lighting its point share one ray (coaxial), so each lens takes
// cos^4 of that ray's angle: the ratio is cos^8. E = 0 keeps the ratio pure.
TEST(WorldEffects, VignettingDimsTheRgbCornerByCos4OfBothLenses) {
  rig::VirtualWorld off = quiet_world();
  off.radiometry.E.setZero();
  rig::VirtualWorld on = off;
  on.vignetting.projector = on.vignetting.rgb = 1;
  VirtualRig rig(off, plain(geometry::make_plate(3000, 3000, 3)));
  rig.set_pose(facing(off.rgb_from_left, 1000));
  const cv::Mat frame = uniform_frame(off, 255);
  const cv::Mat dim = capture_rgb(on, rig, frame), full = capture_rgb(off, rig, frame);
  // Pixels near the corner of the field both devices cover (the projector's is
  // narrower vertically), the centre and an edge.
  const int xs[] = {1250, 639, 1250, 30}, ys[] = {890, 480, 480, 100};
  for (int k = 0; k < 4; ++k) {
    const double c = cos_theta(off.rgb, xs[k], ys[k]);
    const double expected = std::pow(c, 8);
    for (int ch = 0; ch < 3; ++ch) {
      const double lo = dim.at<cv::Vec3b>(ys[k], xs[k])[ch], hi = full.at<cv::Vec3b>(ys[k], xs[k])[ch];
      ASSERT_GT(hi, 100);
      // Each 8-bit level is rounded: the ratio is good to 0.5 / lo + 0.5 ratio / hi.
      EXPECT_NEAR(lo / hi, expected, 0.5 / lo + 0.5 * expected / hi)
          << "pixel " << xs[k] << "," << ys[k] << " channel " << ch;
    }
  }
}

// The IR camera sees a plate filling its view under uniform ambient IR, with and
// without its lens's vignetting: the ratio is cos^4 of each pixel's ray angle.
TEST(WorldEffects, VignettingDimsTheIrCornerByCos4) {
  rig::VirtualWorld off = quiet_world();
  off.ir_sources.clear();
  off.ir_ambient = 0.8;
  rig::VirtualWorld on = off;
  on.vignetting.ir = 1;
  VirtualRig a(off, plain(geometry::make_plate(800, 800, 3))), b(on, plain(geometry::make_plate(800, 800, 3)));
  a.set_pose(facing(geometry::RigidTransform{}, 500));
  b.set_pose(facing(geometry::RigidTransform{}, 500));
  cv::Mat full, dim, unused;
  a.render_ir_pair(true, 1, full, unused);
  b.render_ir_pair(true, 1, dim, unused);
  const int xs[] = {2, 639, 1277, 640, 300}, ys[] = {2, 479, 957, 2, 700};
  for (int k = 0; k < 5; ++k) {
    const double expected = std::pow(cos_theta(off.ir.left, xs[k], ys[k]), 4);
    const double lo = dim.at<std::uint16_t>(ys[k], xs[k]), hi = full.at<std::uint16_t>(ys[k], xs[k]);
    ASSERT_GT(hi, 500);
    // 10-bit rounding of each level, as above.
    EXPECT_NEAR(lo / hi, expected, 0.5 / lo + 0.5 * expected / hi) << "pixel " << xs[k] << "," << ys[k];
  }
  EXPECT_LT(std::pow(cos_theta(off.ir.left, 0, 0), 4), 0.75);  // the default lens loses a quarter at its corner
}

TEST(WorldEffects, DefocusSigmaIsTheThinLensCircleOfConfusion) {
  DefocusLens lens;
  lens.psf_sigma_px = 0.7;
  lens.aperture_mm = 10;
  lens.focus_mm = 1000;
  lens.focal_px = 3200;
  for (const double d : {700.0, 900.0, 1000.0, 1150.0, 1400.0}) {
    // The light cone of one projector pixel has the aperture's diameter at the lens
    // and converges at d_f: at d it is A |d - d_f| / d_f mm wide, and one projector
    // pixel there spans d / f mm.
    const double spot_mm = lens.aperture_mm * std::abs(d - lens.focus_mm) / lens.focus_mm;
    const double circle_px = spot_mm / (d / lens.focal_px);
    EXPECT_NEAR(lens.circle_px(d), circle_px, 1e-9 * (1 + circle_px)) << d;
    // A uniform disc of diameter c has variance (c / 2)^2 / 4 per axis.
    EXPECT_NEAR(lens.sigma_px(d), std::sqrt(0.49 + circle_px * circle_px / 16), 1e-9) << d;
  }
  EXPECT_NEAR(lens.sigma_px(1000), 0.7, 1e-12);  // at the focal plane only the lens's own PSF
}

// Width of a rising edge along row y: the distance between its 25 % and 75 %
// crossings (read by linear interpolation between pixels), from `x0` to `x1`.
double edge_quartile_width(const cv::Mat& img, int y, int x0, int x1, int channel) {
  const auto at = [&](int x) { return static_cast<double>(img.at<cv::Vec3b>(y, x)[channel]); };
  const double lo = at(x0), hi = at(x1);
  const auto cross = [&](double level) {
    for (int x = x0; x < x1; ++x)
      if (at(x) < level && at(x + 1) >= level) return x + (level - at(x)) / (at(x + 1) - at(x));
    return -1.0;
  };
  return cross(lo + 0.75 * (hi - lo)) - cross(lo + 0.25 * (hi - lo));
}

// A plate facing the RGB camera at depth d, lit by a frame black left of the
// projector's centre column and white right of it: the captured edge's spread is the
// projector's sigma(d) seen through the camera.
TEST(WorldEffects, TheProjectedEdgeSpreadsAsTheCircleOfConfusionAtItsDepth) {
  rig::VirtualWorld world = quiet_world();
  world.radiometry.E.setZero();
  world.radiometry.projector_aperture_mm = 10;
  world.radiometry.projector_focus_mm = 1000;
  // White at 140: below full scale even at 800 mm, where (1000 / 800)^2 lifts it by 1.56
  // (a clipped plateau would narrow the edge's quartiles).
  cv::Mat frame = uniform_frame(world, 0);
  frame.colRange(world.projector.width / 2, world.projector.width).setTo(cv::Scalar::all(140));
  DefocusLens lens{world.radiometry.projector_psf_sigma_px, 10, 1000, world.projector.fx};
  const double scale = world.rgb.fx / world.projector.fx;  // camera pixels per projector pixel on one ray
  for (const double d : {800.0, 1250.0}) {
    VirtualRig rig(world, plain(geometry::make_plate(1500, 1500, 3)));
    rig.set_pose(facing(world.rgb_from_left, d));
    const cv::Mat img = capture_rgb(world, rig, frame);
    // The edge column in the camera: where the projector's centre column's ray lands.
    const int x_edge =
        static_cast<int>(std::lround(world.rgb.cx + (world.projector.width / 2 - 0.5 - world.projector.cx) * scale));
    double width = 0;
    int rows = 0;
    for (int y = 400; y < 560; y += 8, ++rows) width += edge_quartile_width(img, y, x_edge - 25, x_edge + 25, 1);
    width /= rows;
    // A Gaussian's quartiles lie 1.349 sigma apart. The projector frame is sampled
    // and read back bilinearly: the bilinear read is a triangle filter of variance
    // 1/6 px^2, added to sigma(d)^2. The level is quantised to 8 bits over a slope
    // of >30 levels a pixel: <0.02 px on each crossing. The triangle's non-Gaussian
    // shape is 1/6 of >3 px^2 of variance, so it moves the quartiles by a few per cent
    // of its share at most: 3 % covers both.
    const double sigma = std::sqrt(lens.sigma_px(d) * lens.sigma_px(d) + 1.0 / 6) * scale;
    EXPECT_NEAR(width / 1.349, sigma, 0.03 * sigma) << "depth " << d << " mm";
  }
}

// Fixed-point search for the point of a sphere (centre c, radius r) whose normal
// is the half-vector between the directions to the light at `light` and to the
// camera at the origin: where a Blinn-Phong lobe peaks.
Eigen::Vector3d highlight_point(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& light) {
  Eigen::Vector3d n = -c.normalized();
  for (int it = 0; it < 200; ++it) {
    const Eigen::Vector3d p = c + r * n;
    n = ((light - p).normalized() + (-p).normalized()).normalized();
  }
  return c + r * n;
}

// The gloss as a ratio: the image with gloss minus the image without, over the
// image without. With albedo 1 that is the lobe itself, free of the fall-off.
template <typename T>
Eigen::Vector2d lobe_centroid(const cv::Mat& glossy, const cv::Mat& matte, int channel, int channels, double& peak) {
  double sx = 0, sy = 0, sw = 0;
  peak = 0;
  cv::Mat ratio(matte.rows, matte.cols, CV_64F, cv::Scalar(0));
  for (int y = 0; y < matte.rows; ++y) {
    for (int x = 0; x < matte.cols; ++x) {
      const double m = matte.ptr<T>(y)[channels * x + channel], g = glossy.ptr<T>(y)[channels * x + channel];
      if (m < 50) continue;
      ratio.at<double>(y, x) = (g - m) / m;
      peak = std::max(peak, (g - m) / m);
    }
  }
  for (int y = 0; y < matte.rows; ++y) {
    for (int x = 0; x < matte.cols; ++x) {
      const double w = ratio.at<double>(y, x);
      if (w < 0.5 * peak) continue;  // the lobe's core, where it stands far above the rounding
      sx += w * x;
      sy += w * y;
      sw += w;
    }
  }
  return Eigen::Vector2d(sx / sw, sy / sw);
}

// A glossy ball in front of the RGB camera under a uniform frame: the projector is
// coaxial with the camera, so the half-vector is the viewing ray and the highlight
// is where the normal points back at the camera, the point nearest its centre.
TEST(WorldEffects, TheRgbHighlightSitsWhereTheNormalFacesTheCamera) {
  rig::VirtualWorld matte = quiet_world();
  matte.radiometry.E.setZero();
  rig::VirtualWorld glossy = matte;
  glossy.gloss = {0.035, 20};
  const Eigen::Vector3d centre(40, -25, 1000);  // off the axis: the highlight is not at the image centre
  const double radius = 50;
  VirtualRig rig(matte, plain(geometry::make_ball(radius, 256, 128)));
  geometry::RigidTransform in_rgb;
  in_rgb.t = centre;
  rig.set_pose(matte.rgb_from_left.inverse() * in_rgb);
  const cv::Mat frame = uniform_frame(matte, 160);
  const cv::Mat g = capture_rgb(glossy, rig, frame), m = capture_rgb(matte, rig, frame);
  double peak = 0;
  const Eigen::Vector2d found = lobe_centroid<std::uint8_t>(g, m, 1, 3, peak);
  const Eigen::Vector2d expected = *matte.rgb.project(highlight_point(centre, radius, Eigen::Vector3d::Zero()));
  // The lobe is symmetric about that point up to the perspective of a 45-px disc
  // 40 px off the axis (hundredths of a pixel); the half-maximum cut on 8-bit ratios
  // moves single boundary pixels, symmetrically on average: half a pixel.
  EXPECT_LT((found - expected).norm(), 0.5) << found.transpose() << " vs " << expected.transpose();
  // Its height is F0 (e + 8) / 8 over the diffuse white: 0.1225, to the rounding of
  // a ~150-level matte image and its ~18-level lobe (one level in 150).
  EXPECT_NEAR(peak, 0.035 * 28 / 8, 1.0 / 150 + 0.005 * 0.1225);
}

// The same ball in front of IR-left with one strobed source beside it: the lobe
// sits where the normal is the half-vector between source and camera.
TEST(WorldEffects, TheIrHighlightSitsAtTheHalfVectorOfSourceAndCamera) {
  rig::VirtualWorld matte = quiet_world();
  matte.ir_sources.resize(1);
  matte.ir_ambient = 0;
  matte.ir_background = 0;
  rig::VirtualWorld glossy = matte;
  glossy.gloss = {0.035, 20};
  const Eigen::Vector3d centre(20, 10, 500);
  const double radius = 50;
  geometry::RigidTransform pose;
  pose.t = centre;
  VirtualRig a(matte, plain(geometry::make_ball(radius, 256, 128))),
      b(glossy, plain(geometry::make_ball(radius, 256, 128)));
  a.set_pose(pose);
  b.set_pose(pose);
  cv::Mat m, g, unused;
  a.render_ir_pair(true, 1, m, unused);
  b.render_ir_pair(true, 1, g, unused);
  double peak = 0;
  const Eigen::Vector2d found = lobe_centroid<std::uint16_t>(g, m, 0, 1, peak);
  // Where the lobe should be: each pixel's Blinn-Phong weight from its own surface
  // point and normal, h between the unit directions to the source and to the camera,
  // cut and weighted as the measured ratio is.
  const Eigen::Vector3d source = matte.ir_sources[0].position_left;
  const render::SurfaceBuffer& view = a.surface(CameraId::ir_left);
  cv::Mat lobe(m.rows, m.cols, CV_64F, cv::Scalar(0));
  double lobe_peak = 0;
  for (int y = view.roi_y0; y < view.roi_y1; ++y) {
    for (int x = view.roi_x0; x < view.roi_x1; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(view.width) + static_cast<std::size_t>(x);
      if (!view.covered(i) || m.at<std::uint16_t>(y, x) < 50) continue;
      const Eigen::Vector3d p = (view.distance[i] * a.renderer(CameraId::ir_left).ray(i)).cast<double>();
      const Eigen::Vector3d h = ((source - p).normalized() - p.normalized()).normalized();
      const double w = glossy.gloss.lobe(view.normal_cam[i].cast<double>().dot(h));
      lobe.at<double>(y, x) = w;
      lobe_peak = std::max(lobe_peak, w);
    }
  }
  double sx = 0, sy = 0, sw = 0;
  for (int y = 0; y < lobe.rows; ++y) {
    for (int x = 0; x < lobe.cols; ++x) {
      const double w = lobe.at<double>(y, x);
      if (w < 0.5 * lobe_peak) continue;
      sx += w * x;
      sy += w * y;
      sw += w;
    }
  }
  const Eigen::Vector2d expected(sx / sw, sy / sw);
  // The measured ratio is that lobe through 10-bit rounding of ~70 levels of gloss on
  // ~600 of matte (1.5 %) and the table's 0.5 % step, which move single pixels across
  // the half-maximum cut, symmetrically on average: a third of a pixel.
  EXPECT_LT((found - expected).norm(), 0.33) << found.transpose() << " vs " << expected.transpose();
  // And it is the half-vector's lobe: the sphere's point whose normal is h lies in its
  // core (the core's radius is ~30 px; perspective skews the centroid off the peak by a
  // small part of it), while a lobe about the viewing ray alone would sit at the point
  // nearest the camera, ~45 px away.
  const Eigen::Vector2d half_vector_point = *matte.ir.left.project(highlight_point(centre, radius, source));
  const Eigen::Vector2d nearest_point =
      *matte.ir.left.project(highlight_point(centre, radius, Eigen::Vector3d::Zero()));
  EXPECT_LT((found - half_vector_point).norm(), 5.0) << half_vector_point.transpose();
  EXPECT_GT((found - nearest_point).norm(), 20.0) << nearest_point.transpose();
  // The peak ratio is the lobe's F0 (e + 8) / 8, to 10-bit rounding and the table's step.
  EXPECT_NEAR(peak, 0.035 * 28 / 8, 0.01);
}

// Room light only (black frame, no projector black level): a plate facing the
// camera gets E; tilted towards the ceiling it gets more, by the hemisphere law.
TEST(WorldEffects, RoomLightFollowsTheHemisphereLaw) {
  rig::VirtualWorld world = quiet_world();
  world.radiometry.E = Eigen::Vector3d(0.5, 0.5, 0.5);  // high enough for precise 8-bit ratios
  world.radiometry.ambient_sky_fraction = 0.5;
  const Eigen::Vector3d up = world.rgb_from_left.R * Eigen::Vector3d(0, -1, 0);
  const cv::Mat frame = uniform_frame(world, 0);
  VirtualRig rig(world, plain(geometry::make_plate(300, 300, 3)));
  auto capture = RgbCapture::create(world, 3);
  ASSERT_TRUE(capture.is_ok());
  capture->set_noise(false);
  cv::Mat out(world.rgb.height, world.rgb.width, CV_8UC3);
  const auto level_at = [&](const geometry::RigidTransform& in_rgb) {
    rig.set_pose(world.rgb_from_left.inverse() * in_rgb);
    RgbCaptureStats stats;
    EXPECT_TRUE(capture->capture(rig.surface(CameraId::rgb), Eigen::Vector3f::Ones(), frame, out, stats).is_ok());
    return static_cast<double>(out.at<cv::Vec3b>(480, 640)[1]);
  };
  geometry::RigidTransform face;
  face.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI, 0, 0));
  face.t = Eigen::Vector3d(0, 0, 1000);
  const double facing_level = level_at(face);
  EXPECT_NEAR(facing_level, 0.5 * 255, 0.5);  // E holds for a surface facing the camera
  for (const double tilt : {-1.0, -0.5, 0.5, 1.0}) {
    geometry::RigidTransform tilted = face;
    tilted.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(tilt, 0, 0)) * face.R;
    const Eigen::Vector3d n = tilted.R * Eigen::Vector3d::UnitZ();
    const double sky = 0.5 + 0.5 * (1 + n.dot(up)) / (1 + Eigen::Vector3d(0, 0, -1).dot(up));
    // Rounding of both 8-bit levels.
    EXPECT_NEAR(level_at(tilted) / facing_level, sky, 0.5 / facing_level * (1 + sky)) << "tilt " << tilt;
  }
}

// A plate moving across IR-left's view at 500 mm/s, exposed 10 ms: the motion
// blur's extent is the image motion over the exposure, f v T / z.
TEST(WorldEffects, TheIrMotionBlurSpansTheImageMotionOverTheExposure) {
  rig::VirtualWorld world = quiet_world();
  world.ir_sources.clear();
  world.ir_ambient = 0.8;
  world.ir_exposure_ms = 10;
  Trajectory move;
  move.centre = facing(geometry::RigidTransform{}, 500, 0.08);  // rolled: the edge's sub-pixel phase varies by row
  move.amplitude_mm = Eigen::Vector3d(100, 0, 0);
  move.period_s = 2 * M_PI * 100 / 500;  // 500 mm/s through the centre at t = 0
  // The travel over [-T/2, T/2] of x = A sin(2 pi t / P), and its image at z = 500.
  const double travel_mm = 2 * 100 * std::sin(2 * M_PI * 0.005 / move.period_s);
  const double extent_px = world.ir.left.fx * travel_mm / 500;
  VirtualRig rig(world, plain(geometry::make_plate(100, 100, 3)));
  rig.set_exposure(move, 0);
  EXPECT_LT((rig.pose().t - move.at(0).t).norm(), 1e-12);  // the pose is the exposure's middle

  MotionBlur blur;
  blur.measure(rig.surface(CameraId::ir_left), world.ir.left, move.at(-0.005), move.at(0.005));
  // Pure translation parallel to the image plane: every point moves f dx / z.
  EXPECT_NEAR(blur.extent_px(), extent_px, 1e-3 * extent_px);

  cv::Mat img, unused;
  rig.render_ir_pair(true, 1, img, unused);
  // The plate's left edge near x = 640 - 180 px: a box of the motion's length
  // turns its step into a straight ramp that long, so its quartiles are L / 2 apart.
  const auto at = [&](int y, int x) { return static_cast<double>(img.at<std::uint16_t>(y, x)); };
  double sum = 0;
  int rows = 0;
  for (int y = 380; y < 580; y += 2) {
    int x0 = 380, x1 = 560;
    const double lo = at(y, x0), hi = at(y, x1);
    const auto cross = [&](double level) {
      for (int x = x0; x < x1; ++x)
        if (at(y, x) < level && at(y, x + 1) >= level) return x + (level - at(y, x)) / (at(y, x + 1) - at(y, x));
      return -1000.0;
    };
    sum += 2 * (cross(lo + 0.75 * (hi - lo)) - cross(lo + 0.25 * (hi - lo)));
    ++rows;
  }
  // Sub-exposures one pixel of travel apart make the ramp a staircase of ~1 px
  // steps softened by the bilinear read; the roll spreads the edge's sub-pixel phase
  // over the 100 rows, so its error averages out to well under a step: 0.3 px.
  EXPECT_NEAR(sum / rows, extent_px, 0.3);
}

TEST(WorldEffects, TheRgbMotionBlurSpansTheImageMotionOverTheExposure) {
  // Without lens distortion: the blur follows the pinhole image motion (its
  // distortion term is a per cent of the motion at the edge here, motion_blur.hpp).
  rig::VirtualWorld world = quiet_world();
  world.rgb.distortion = geometry::Distortion{};
  VirtualRig rig(world, plain(geometry::make_plate(100, 100, 3)));
  // The plate faces the RGB camera 500 mm away, rolled so the edge's sub-pixel
  // phase varies by row, and slides d = 4 mm along the camera's x axis over the
  // exposure (0.25 m/s for 16 ms): a translation parallel to the image plane, so
  // every point's image moves f d / z.
  const geometry::RigidTransform mid = facing(world.rgb_from_left, 500, 0.08);
  const double travel_mm = 4;
  const Eigen::Vector3d half = world.rgb_from_left.R.transpose() * Eigen::Vector3d(travel_mm / 2, 0, 0);
  geometry::RigidTransform start = mid, end = mid;
  start.t -= half;
  end.t += half;
  const double extent_px = world.rgb.fx * travel_mm / 500;
  rig.set_pose(mid);
  MotionBlur* motion = rig.rgb_motion(start, end);
  ASSERT_NE(motion, nullptr);
  EXPECT_NEAR(motion->extent_px(), extent_px, 1e-3 * extent_px);
  EXPECT_EQ(rig.rgb_motion(mid, mid), nullptr);  // standing still: no blur

  auto capture = RgbCapture::create(world, 3);
  ASSERT_TRUE(capture.is_ok());
  capture->set_noise(false);
  const cv::Mat white = uniform_frame(world, 60);
  cv::Mat sharp(world.rgb.height, world.rgb.width, CV_8UC3), moved = sharp.clone();
  RgbCaptureStats stats;
  ASSERT_TRUE(capture->capture(rig.surface(CameraId::rgb), Eigen::Vector3f::Ones(), white, cv::Mat(), 1.f, sharp, stats)
                  .is_ok());
  ASSERT_TRUE(capture
                  ->capture(rig.surface(CameraId::rgb), Eigen::Vector3f::Ones(), white, cv::Mat(), 1.f, moved, stats,
                            rig.rgb_motion(start, end))
                  .is_ok());
  // The plate's left edge: a box of the motion's length turns its step into a
  // straight ramp that long, so its quartiles are L / 2 apart (green channel).
  const double edge = world.rgb.cx - world.rgb.fx * 50 / 500;
  const int x0 = static_cast<int>(edge - 2 * extent_px) - 4, x1 = static_cast<int>(edge + 2 * extent_px) + 4;
  // The plate is brighter away from its edge (the light falls off with the angle
  // and the distance), so the top of the ramp is read where the ramp ends, not far
  // inside the plate: `top` pixels right of the edge.
  const auto width = [&](const cv::Mat& img, int top) {
    double sum = 0;
    int rows = 0;
    const int cy = static_cast<int>(world.rgb.cy);
    for (int y = cy - 100; y < cy + 100; y += 2) {
      const auto at = [&](int x) { return static_cast<double>(img.at<cv::Vec3b>(y, x)[1]); };
      const double lo = at(x0), hi = at(static_cast<int>(edge) + top);
      const auto cross = [&](double level) {
        for (int x = x0; x < x1; ++x)
          if (at(x) < level && at(x + 1) >= level) return x + (level - at(x)) / (at(x + 1) - at(x));
        return -1000.0;
      };
      sum += 2 * (cross(lo + 0.75 * (hi - lo)) - cross(lo + 0.25 * (hi - lo)));
      ++rows;
    }
    return sum / rows;
  };
  // The still plate's edge is a step, spread over the one pixel it crosses: the
  // quartiles of a one-pixel ramp are half a pixel apart.
  EXPECT_LT(width(sharp, 3), 1.5);
  // Sub-exposures a pixel of travel apart make the ramp a staircase of ~1 px steps
  // (softened by the bilinear read), and the plate's brightness still rises a
  // little along the ramp: within one step, 1 px, of the motion's length.
  EXPECT_NEAR(width(moved, static_cast<int>(extent_px / 2) + 3), extent_px, 1.0);
}

TEST(WorldEffects, ThePrintedMarkerIsDarkerThanNominalByTheDotGain) {
  markers::PrintModel printer;
  printer.dot_gain = 0.12;
  printer.edge_blur_s = 0.01;
  const double nominal = markers::kNaiveMarkerReflectance;  // 77 / 255
  const double a = 1 - nominal;                             // the ink's coverage
  EXPECT_NEAR(printer.reflectance(nominal), nominal - 4 * 0.12 * a * (1 - a), 1e-12);
  EXPECT_EQ(printer.reflectance(1.0), 1.0);  // paper stays paper
  EXPECT_EQ(printer.reflectance(0.0), 0.0);  // solid ink stays solid
  EXPECT_NEAR(printer.blur_s(0.04), std::hypot(0.04, 0.01), 1e-12);

  // The texture the object carries: the appliance's nominal object and the one the
  // printer made. The marker's dark parts reach the reflectance itself.
  const auto darkest = [](const markers::MarkerTexture& t) {
    float m = 1;
    for (double u = -0.7; u <= 0.7; u += 0.01)
      for (double v = -0.7; v <= 0.7; v += 0.01) m = std::min(m, t.sample(u, v));
    return static_cast<double>(m);
  };
  markers::MarkerLayout layout;
  const render::SceneObject as_designed(geometry::make_plate(50, 50, 3), layout, markers::Appearance::naive);
  const render::SceneObject as_printed(geometry::make_plate(50, 50, 3), layout, markers::Appearance::naive,
                                       markers::kDefaultSmoothingSigmaS, printer);
  EXPECT_NEAR(darkest(as_designed.visible_texture()), nominal, 1e-3);
  EXPECT_NEAR(darkest(as_printed.visible_texture()), printer.reflectance(nominal), 1e-3);
  EXPECT_NEAR(darkest(as_printed.ir_texture()), printer.reflectance(nominal), 1e-3);

  // The virtual rig prints its object with the world's printer, whatever it was given.
  rig::VirtualWorld world = rig::VirtualWorld::paper_default();
  world.print = printer;
  VirtualRig rig(world, render::SceneObject(geometry::make_plate(50, 50, 3), layout, markers::Appearance::naive));
  EXPECT_NEAR(darkest(rig.object().visible_texture()), printer.reflectance(nominal), 1e-3);
}

// The ink's colour: a grey patch of reflectance r captures as 1 - k_c (1 - r) per
// channel, white stays white.
TEST(WorldEffects, ThePrintersInkShiftsEachChannel) {
  rig::VirtualWorld world = quiet_world();
  world.radiometry.E.setZero();
  world.print.ink_density_rgb = Eigen::Vector3d(0.9, 1.0, 1.1);
  rig::VirtualWorld neutral = world;
  neutral.print = markers::PrintModel{};
  VirtualRig rig(neutral, plain(geometry::make_plate(300, 300, 3)));
  rig.set_pose(facing(world.rgb_from_left, 1000));
  render::SurfaceBuffer grey = rig.surface(CameraId::rgb);
  for (auto& a : grey.albedo_visible) a = 0.5f;
  const cv::Mat frame = uniform_frame(world, 255);
  const auto capture = [&](const rig::VirtualWorld& w) {
    auto c = RgbCapture::create(w, 3);
    c->set_noise(false);
    cv::Mat out(w.rgb.height, w.rgb.width, CV_8UC3);
    RgbCaptureStats stats;
    EXPECT_TRUE(c->capture(grey, Eigen::Vector3f::Ones(), frame, out, stats).is_ok());
    return out;
  };
  const cv::Vec3b inked = capture(world).at<cv::Vec3b>(480, 640), plain_grey = capture(neutral).at<cv::Vec3b>(480, 640);
  for (int ch = 0; ch < 3; ++ch) {
    const double expected = (1 - world.print.ink_density_rgb[ch] * 0.5) / 0.5;
    EXPECT_NEAR(inked[ch] / static_cast<double>(plain_grey[ch]), expected, 0.5 / plain_grey[ch] * (1 + expected))
        << "channel " << ch;
  }
}

}  // namespace
}  // namespace fabmark::sim
