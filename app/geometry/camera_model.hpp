// SPDX-License-Identifier: MIT
// Pinhole camera with Brown-Conrady distortion, with OpenCV's meaning of every
// coefficient (k1 k2 p1 p2 k3), so calibration files and OpenCV agree:
//   r^2 = x^2 + y^2
//   x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y' = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x' + cx,  v = fy y' + cy
// Pixel centres are at integer coordinates (OpenCV convention).
#pragma once

#include <Eigen/Core>
#include <optional>

namespace fabmark::geometry {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  [[nodiscard]] bool is_zero() const noexcept { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct PinholeCamera {
  double fx = 1000, fy = 1000, cx = 639.5, cy = 479.5;
  Distortion distortion;
  int width = 1280, height = 960;

  [[nodiscard]] Eigen::Matrix3d K() const;

  // Normalised image coordinates (z = 1 plane) -> distorted normalised coordinates.
  [[nodiscard]] Eigen::Vector2d distort(const Eigen::Vector2d& xn) const noexcept;
  // d(distort)/d(xn), for Newton steps and Jacobians.
  [[nodiscard]] Eigen::Matrix2d distort_jacobian(const Eigen::Vector2d& xn) const noexcept;
  // Inverse of distort by Newton's method; converges to 1e-6 px in the image
  // wherever the distortion map is invertible (empty where it is not).
  [[nodiscard]] std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& xd) const noexcept;

  [[nodiscard]] Eigen::Vector2d normalized_to_pixel(const Eigen::Vector2d& xn) const noexcept;
  [[nodiscard]] std::optional<Eigen::Vector2d> pixel_to_normalized(const Eigen::Vector2d& px) const noexcept;

  // Camera-frame point (mm) to pixel; empty behind the camera.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& x_cam) const noexcept;
  // Unit ray through a pixel in the camera frame.
  [[nodiscard]] std::optional<Eigen::Vector3d> ray(const Eigen::Vector2d& px) const noexcept;

  [[nodiscard]] bool contains(const Eigen::Vector2d& px, double margin = 0) const noexcept {
    return px.x() >= margin - 0.5 && px.y() >= margin - 0.5 && px.x() <= width - 0.5 - margin &&
           px.y() <= height - 0.5 - margin;
  }
};

}  // namespace fabmark::geometry
