// SPDX-License-Identifier: MIT
#include "synthetic_rig.hpp"

#include <cmath>

namespace fabmark::compensation::testing {

rig::VirtualWorld synthetic_rig() {
  rig::VirtualWorld rig;
  rig.rgb = geometry::PinholeCamera{1400, 1400, 639.5, 479.5, {}, 1280, 960};
  rig.projector = geometry::PinholeCamera{1250, 1250, 639.5, 399.5, {}, 1280, 800};
  rig.radiometry.V << 0.42, 0.05, 0.02,  //
      0.06, 0.40, 0.05,                  //
      0.02, 0.07, 0.38;
  rig.radiometry.E = Eigen::Vector3d(0.03, 0.03, 0.035);
  rig.radiometry.reference_distance_mm = 1000;
  rig.radiometry.projector_psf_sigma_px = 0.7;
  rig.rgb_sensor = rig::SensorModel{8, 0.8, 0.04, 0.6};
  return rig;
}

render::SurfaceBuffer plane(const rig::VirtualWorld& rig, double depth_mm,
                            const std::function<float(float, float)>& albedo) {
  render::SurfaceBuffer s;
  s.resize(rig.rgb.width, rig.rgb.height);
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(s.width) + static_cast<std::size_t>(x);
      const Eigen::Vector3d r = *rig.rgb.ray(Eigen::Vector2d(x, y));
      const double t = depth_mm / r.z();
      const Eigen::Vector3f p = (r * t).cast<float>();
      s.triangle[i] = 0;
      s.depth[i] = static_cast<float>(depth_mm);
      s.distance[i] = static_cast<float>(t);
      s.point_model[i] = p;
      s.normal_cam[i] = Eigen::Vector3f(0, 0, -1);
      s.cos_incidence[i] = static_cast<float>(r.z());
      s.albedo_visible[i] = albedo(p.x(), p.y());
    }
  }
  return s;
}

PixelMap geometric_map(const rig::VirtualWorld& rig) {
  PixelMap m;
  m.camera_width = rig.rgb.width;
  m.camera_height = rig.rgb.height;
  m.projector_width = rig.projector.width;
  m.projector_height = rig.projector.height;
  m.projector_of_camera.assign(static_cast<std::size_t>(m.camera_width) * static_cast<std::size_t>(m.camera_height),
                               -1);
  for (int y = 0; y < m.camera_height; ++y) {
    for (int x = 0; x < m.camera_width; ++x) {
      const auto p = rig.projector.project(*rig.rgb.ray(Eigen::Vector2d(x, y)));
      if (!p) continue;
      const long u = std::lround(p->x()), v = std::lround(p->y());
      if (u < 0 || v < 0 || u >= m.projector_width || v >= m.projector_height) continue;
      m.projector_of_camera[static_cast<std::size_t>(y) * static_cast<std::size_t>(m.camera_width) +
                            static_cast<std::size_t>(x)] = static_cast<std::int32_t>(v * m.projector_width + u);
    }
  }
  build_inverse(m);
  return m;
}

ColourMixing plane_mixing(const rig::VirtualWorld& rig) {
  ColourMixing m;
  m.width = rig.rgb.width;
  m.height = rig.rgb.height;
  m.plane_distance_mm = rig.radiometry.reference_distance_mm;
  const auto n = static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height);
  m.V.resize(n);
  m.E.assign(n, rig.radiometry.E.cast<float>());
  m.distance_mm.resize(n);
  m.valid.assign(n, 1);
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(m.width) + static_cast<std::size_t>(x);
      const double z = rig.rgb.ray(Eigen::Vector2d(x, y))->z();
      m.V[i] = rig.radiometry.V.cast<float>() * static_cast<float>(z * z * z);
      m.distance_mm[i] = static_cast<float>(m.plane_distance_mm / z);
    }
  }
  return m;
}

}  // namespace fabmark::compensation::testing
