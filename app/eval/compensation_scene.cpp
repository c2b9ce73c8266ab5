// SPDX-License-Identifier: MIT
#include "app/eval/compensation_scene.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "app/compensation/surface_texture.hpp"
#include "app/compensation/target_appearance.hpp"

namespace fabmark::eval {
namespace {
// A pixel belongs to a printed marker where the print is darker than the white
// body by more than the renderer's rounding (albedo 1 is white).
constexpr float kMarkerAlbedo = 0.99f;
}  // namespace

geometry::RigidTransform cone_pose(const rig::VirtualWorld& world, double distance, double spin, double shift_x_mm,
                                   double shift_y_mm) {
  Eigen::Matrix3d up;
  up << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // model x -> x, y -> z (away), z -> -y (up)
  const Eigen::Matrix3d tilt = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0));  // look down a little
  const Eigen::Matrix3d R = tilt * up * geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, spin));
  const geometry::RigidTransform model_to_rgb{
      R, Eigen::Vector3d(shift_x_mm, shift_y_mm, distance) - R * Eigen::Vector3d(0, 0, 50)};
  return world.rgb_from_left.inverse() * model_to_rgb;
}

Result<Truth> truth_at(sim::VirtualRig& world, const compensation::PixelMap& map) {
  // The rainbow fitted to the object, as the stage fits it.
  compensation::SurfaceTexture rainbow;
  const geometry::Bounds bounds = world.object().mesh().bounds();
  rainbow.fit_to(bounds.min.z(), bounds.max.z());
  Truth t;
  t.surface = world.surface(sim::CameraId::rgb);
  const render::SurfaceBuffer& s = t.surface;
  const compensation::ModelView view{s.width, s.height, s.triangle, s.distance, s.point_model, s.normal_cam};
  cv::Mat distance, keys;
  FABMARK_TRY(compensation::render_target(view, world.rig().rgb, rainbow,
                                          compensation::SurfaceKeying{Eigen::Vector3f::Constant(-128.f), 0.25f},
                                          t.target, distance, keys));
  t.object = cv::Mat::zeros(s.height, s.width, CV_8U);
  t.markers = t.object.clone();
  t.rest = t.object.clone();
  for (std::size_t i = 0; i < s.triangle.size(); ++i) {
    if (!s.covered(i) || i >= map.projector_of_camera.size() || map.projector_of_camera[i] < 0) continue;
    t.object.data[i] = 255;
    (s.albedo_visible[i] < kMarkerAlbedo ? t.markers : t.rest).data[i] = 255;
  }
  return t;
}

double mean_abs(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, int channel) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < mask.total(); ++i) {
    if (mask.data[i] == 0) continue;
    sum += std::abs(static_cast<int>(a.data[3 * i + static_cast<std::size_t>(channel)]) -
                    b.data[3 * i + static_cast<std::size_t>(channel)]);
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0;
}

std::string format_line(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

}  // namespace fabmark::eval
