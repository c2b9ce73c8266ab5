// SPDX-License-Identifier: MIT
// What one camera sees of the object, per pixel, before any light is computed: the
// virtual rig's G-buffer. IR shading, the RGB capture of the projection, ground
// truth (depth, surface points) and the compensation's target all read it.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace fabmark::render {

// The triangle index of a pixel that sees the virtual rig's occluder (a hand in
// the way, sim/occluder.hpp) instead of the object: shaded, but not the object.
constexpr std::int32_t kOccluderTriangle = -2;

struct SurfaceBuffer {
  int width = 0;
  int height = 0;
  // Every covered pixel lies inside [x0, x1) x [y0, y1); outside it all is background.
  int roi_x0 = 0, roi_y0 = 0, roi_x1 = 0, roi_y1 = 0;
  // Per pixel, row-major (index = y * width + x). Pixels that see no object have
  // triangle == -1 and depth == +infinity; their other fields are unspecified.
  // Pixels that see the occluder have triangle == kOccluderTriangle.
  std::vector<std::int32_t> triangle;
  std::vector<float> depth;                  // camera-frame z, mm
  std::vector<float> distance;               // from the camera centre along the ray, mm
  std::vector<Eigen::Vector3f> point_model;  // surface point, model frame, mm
  std::vector<Eigen::Vector3f> normal_cam;   // unit outward normal, camera frame
  std::vector<float> cos_incidence;          // dot(normal, -ray): foreshortening for a source at the camera
  std::vector<float> albedo_ir;              // reflectance in the IR band (1 = background material)
  std::vector<float> albedo_visible;         // reflectance in the visible band (1 = white)

  void resize(int w, int h) {
    width = w;
    height = h;
    const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    triangle.assign(n, -1);
    depth.assign(n, 0.f);
    distance.assign(n, 0.f);
    point_model.assign(n, Eigen::Vector3f::Zero());
    normal_cam.assign(n, Eigen::Vector3f::UnitZ());
    cos_incidence.assign(n, 0.f);
    albedo_ir.assign(n, 1.f);
    albedo_visible.assign(n, 1.f);
    std::fill(depth.begin(), depth.end(), std::numeric_limits<float>::infinity());
    roi_x0 = roi_y0 = roi_x1 = roi_y1 = 0;
  }
  // The object is seen here.
  [[nodiscard]] bool covered(std::size_t i) const noexcept { return triangle[i] >= 0; }
  // Something that reflects light is seen here: the object or the occluder.
  [[nodiscard]] bool seen(std::size_t i) const noexcept { return triangle[i] != -1; }
};

// Several objects in one view: `into` takes every pixel where `from` sees a surface
// nearer than its own (each rendered alone by the same renderer; the triangle
// index then names a triangle of whichever object won the pixel). With `owner`
// (one entry per pixel), each pixel taken is marked `id`: which object it shows.
inline void take_nearer(const SurfaceBuffer& from, SurfaceBuffer& into, std::span<std::uint8_t> owner = {},
                        std::uint8_t id = 0) {
  if (from.width != into.width || from.height != into.height || from.roi_x0 >= from.roi_x1) return;
  for (int y = from.roi_y0; y < from.roi_y1; ++y) {
    for (int x = from.roi_x0; x < from.roi_x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(from.width) + x;
      if (from.triangle[i] < 0 || !(from.depth[i] < into.depth[i])) continue;
      into.triangle[i] = from.triangle[i];
      into.depth[i] = from.depth[i];
      into.distance[i] = from.distance[i];
      into.point_model[i] = from.point_model[i];
      into.normal_cam[i] = from.normal_cam[i];
      into.cos_incidence[i] = from.cos_incidence[i];
      into.albedo_ir[i] = from.albedo_ir[i];
      into.albedo_visible[i] = from.albedo_visible[i];
      if (i < owner.size()) owner[i] = id;
    }
  }
  if (into.roi_x0 >= into.roi_x1) {
    into.roi_x0 = from.roi_x0, into.roi_x1 = from.roi_x1, into.roi_y0 = from.roi_y0, into.roi_y1 = from.roi_y1;
  } else {
    into.roi_x0 = std::min(into.roi_x0, from.roi_x0), into.roi_x1 = std::max(into.roi_x1, from.roi_x1);
    into.roi_y0 = std::min(into.roi_y0, from.roi_y0), into.roi_y1 = std::max(into.roi_y1, from.roi_y1);
  }
}

}  // namespace fabmark::render
