// SPDX-License-Identifier: MIT
// Where the ink of a re-imported print is: per marker, the darkness-weighted
// centroid of its neighbourhood, and the darkest point outside every marker.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "app/fabrication/export_options.hpp"
#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"

namespace fabmark::fabrication::testing {

// The darkness-weighted centroid of each marker's neighbourhood, and the largest
// darkness found outside every marker's neighbourhood.
struct InkCentroids {
  std::vector<Eigen::Vector3d> moment;
  std::vector<double> mass;
  double stray = 0;

  explicit InkCentroids(std::size_t n) : moment(n, Eigen::Vector3d::Zero()), mass(n, 0) {}
  // Adds darkness f over area dA at p.
  void add(const markers::MarkerLayout& l, const Eigen::Vector3d& p, double f, double area) {
    for (std::size_t m = 0; m < l.markers.size(); ++m) {
      if ((p - l.markers[m].centre).norm() < 0.8 * 1.4143 * l.markers[m].size) {
        moment[m] += f * area * p;
        mass[m] += f * area;
        return;
      }
    }
    stray = std::max(stray, f);
  }
  // The centroid's offset from the layout centre in the marker's tangent plane
  // (the normal component is the surface's sagitta, not a printing error).
  [[nodiscard]] double in_plane_error(const markers::MarkerPlacement& mk, std::size_t m) const {
    const Eigen::Vector3d d = moment[m] / mass[m] - mk.centre;
    return std::hypot(d.dot(mk.tangent), d.dot(mk.bitangent()));
  }
};

inline float bilinear(const cv::Mat& grey, double x, double y) {
  x = std::clamp(x, 0.0, grey.cols - 1.001);
  y = std::clamp(y, 0.0, grey.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int yy, int xx) { return static_cast<double>(grey.at<std::uint8_t>(yy, xx)); };
  return static_cast<float>((at(y0, x0) * (1 - fx) + at(y0, x0 + 1) * fx) * (1 - fy) +
                            (at(y0 + 1, x0) * (1 - fx) + at(y0 + 1, x0 + 1) * fx) * fy);
}

// The ink of a mesh with texture coordinates into `atlas` (OpenCV BGR), integrated
// by the midpoint rule over sub-triangles half an atlas texel across.
inline InkCentroids atlas_ink(const geometry::TriangleMesh& mesh_in, const cv::Mat& atlas,
                              const markers::MarkerLayout& layout, const ExportOptions& o) {
  const geometry::TriangleMesh* mesh = &mesh_in;
  std::vector<cv::Mat> bgr;
  cv::split(atlas, bgr);
  const cv::Mat& green = bgr[1];
  InkCentroids ink(layout.markers.size());
  for (std::size_t t = 0; t < mesh->triangles.size(); ++t) {
    const auto& tri = mesh->triangles[t];
    const Eigen::Vector3d a = mesh->vertices[tri[0]].cast<double>(), b = mesh->vertices[tri[1]].cast<double>(),
                          c = mesh->vertices[tri[2]].cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const auto& uv = mesh->corner_uvs[t];
    const Eigen::Vector2d size(green.cols, green.rows);
    auto texels = [&](int i, int j) { return (uv[i] - uv[j]).cast<double>().cwiseProduct(size).norm(); };
    const double longest = std::max({texels(0, 1), texels(1, 2), texels(2, 0)});
    // Midpoint rule on sub-triangles half a texel across in the atlas: finer than its texels.
    const int n = std::max(1, static_cast<int>(std::ceil(longest / 0.5)));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; i + j < n; ++j) {
        for (int up = 0; up < 2 && (up == 0 || i + j + 1 < n); ++up) {
          // Centroid of sub-triangle (i, j) pointing up (0) or down (1), in barycentrics.
          const double l1 = up == 0 ? (i + 1.0 / 3) / n : (i + 2.0 / 3) / n;
          const double l2 = up == 0 ? (j + 1.0 / 3) / n : (j + 2.0 / 3) / n;
          const double l0 = 1 - l1 - l2;
          const Eigen::Vector3d p = l0 * a + l1 * b + l2 * c;
          const Eigen::Vector2d u = l0 * uv[0].cast<double>() + l1 * uv[1].cast<double>() + l2 * uv[2].cast<double>();
          const float g = bilinear(green, u.x() * green.cols - 0.5, (1 - u.y()) * green.rows - 0.5);
          const double f = (o.background_rgb[1] - g) / (o.background_rgb[1] - o.marker_rgb[1]);
          ink.add(layout, p, f, area / (n * n));
        }
      }
    }
  }
  return ink;
}

// The ink of a vertex-coloured mesh, darkness f per vertex, integrated exactly for
// colour linear over each triangle.
inline InkCentroids vertex_colour_ink(const geometry::TriangleMesh& mesh_in, const std::vector<double>& f,
                                      const markers::MarkerLayout& layout) {
  const geometry::TriangleMesh* mesh = &mesh_in;
  InkCentroids ink(layout.markers.size());
  for (const auto& t : mesh->triangles) {
    const Eigen::Vector3d x[3] = {mesh->vertices[t[0]].cast<double>(), mesh->vertices[t[1]].cast<double>(),
                                  mesh->vertices[t[2]].cast<double>()};
    const double area = 0.5 * (x[1] - x[0]).cross(x[2] - x[0]).norm();
    const double fs = f[t[0]] + f[t[1]] + f[t[2]];
    if (fs <= 0) continue;
    // Exact for colour linear over the triangle: the integral of f is A * mean(f),
    // of f x is A / 12 * (sum f_i x_i + sum f_i * sum x_i).
    const Eigen::Vector3d first =
        area / 12 * (f[t[0]] * x[0] + f[t[1]] * x[1] + f[t[2]] * x[2] + fs * (x[0] + x[1] + x[2]));
    const double mass = area * fs / 3;
    ink.add(layout, first / mass, mass, 1.0);
  }
  return ink;
}

}  // namespace fabmark::fabrication::testing
