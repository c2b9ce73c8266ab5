// SPDX-License-Identifier: MIT
// What the image-texture tests share: a temporary folder for their pictures, and a
// flat quad seen square-on by a camera with one pixel per step of the quad's UVs,
// as a hand-built model view (no rasteriser: each pixel's surface point and
// triangle are known exactly, so expected colours follow from the UVs alone).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/compensation/target_appearance.hpp"
#include "app/geometry/mesh.hpp"

namespace fabmark::compensation::testing {

inline std::string temp_folder() {
  std::string dir = ::testing::TempDir() + "fabmark_texture_XXXXXX";
  if (::mkdtemp(dir.data()) == nullptr) ADD_FAILURE() << "mkdtemp " << dir;
  return dir;
}

// The square [0, 100]^2 mm on z = 0, UV = position / 100, two triangles split on
// the diagonal u = v.
inline geometry::TriangleMesh unit_quad() {
  geometry::TriangleMesh m;
  m.vertices = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.corner_uvs = {{Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0), Eigen::Vector2f(1, 1)},
                  {Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 1), Eigen::Vector2f(0, 1)}};
  m.compute_vertex_normals();
  return m;
}

// A w x h view of the quad where pixel (x, y) sees UV (u0 + du x, v0 - dv y): the
// surface point 100 (u, v), on the triangle of that side of the diagonal.
struct QuadView {
  int width, height;
  std::vector<std::int32_t> triangle;
  std::vector<float> distance;
  std::vector<Eigen::Vector3f> point, normal;
  geometry::PinholeCamera camera;

  QuadView(int w, int h, float u0, float du, float v0, float dv) : width(w), height(h) {
    const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    triangle.resize(n);
    distance.assign(n, 500.f);
    point.resize(n);
    normal.assign(n, Eigen::Vector3f(0, 0, -1));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float u = u0 + du * static_cast<float>(x), v = v0 - dv * static_cast<float>(y);
        const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        point[i] = Eigen::Vector3f(100 * u, 100 * v, 0);
        triangle[i] = u >= v ? 0 : 1;
      }
    camera.width = w;
    camera.height = h;
    camera.fx = camera.fy = 500;
    camera.cx = (w - 1) / 2.0;
    camera.cy = (h - 1) / 2.0;
  }
  [[nodiscard]] ModelView view() const { return {width, height, triangle, distance, point, normal}; }
};

}  // namespace fabmark::compensation::testing
