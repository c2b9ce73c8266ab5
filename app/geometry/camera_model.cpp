// SPDX-License-Identifier: MIT
#include "app/geometry/camera_model.hpp"

#include <Eigen/LU>
#include <cmath>

namespace fabmark::geometry {

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xn) const noexcept {
  const auto& d = distortion;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}

Eigen::Matrix2d PinholeCamera::distort_jacobian(const Eigen::Vector2d& xn) const noexcept {
  const auto& d = distortion;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double dradial_dr2 = d.k1 + r2 * (2 * d.k2 + 3 * d.k3 * r2);
  const double drx = dradial_dr2 * 2 * x, dry = dradial_dr2 * 2 * y;
  Eigen::Matrix2d j;
  j(0, 0) = radial + x * drx + 2 * d.p1 * y + 6 * d.p2 * x;
  j(0, 1) = x * dry + 2 * d.p1 * x + 2 * d.p2 * y;
  j(1, 0) = y * drx + 2 * d.p1 * x + 2 * d.p2 * y;
  j(1, 1) = radial + y * dry + 6 * d.p1 * y + 2 * d.p2 * x;
  return j;
}

std::optional<Eigen::Vector2d> PinholeCamera::undistort(const Eigen::Vector2d& xd) const noexcept {
  if (distortion.is_zero()) return xd;
  // Tolerance in normalised units equivalent to 1e-7 px, ten times tighter than
  // the 1e-6 px promised, so the pixel error after K is safely below it.
  const double tol = 1e-7 / std::max(fx, fy);
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector2d r = distort(x) - xd;
    if (r.norm() < tol) return x;
    const Eigen::Matrix2d j = distort_jacobian(x);
    const double det = j.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12) return std::nullopt;
    Eigen::Vector2d step = j.inverse() * r;
    // Damp long steps: far from the solution Newton can jump past the region
    // where the polynomial is monotonic.
    const double n = step.norm();
    if (n > 0.5) step *= 0.5 / n;
    x -= step;
    if (!x.allFinite()) return std::nullopt;
  }
  if ((distort(x) - xd).norm() < tol * 10) return x;
  return std::nullopt;
}

Eigen::Vector2d PinholeCamera::normalized_to_pixel(const Eigen::Vector2d& xn) const noexcept {
  const Eigen::Vector2d d = distort(xn);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

std::optional<Eigen::Vector2d> PinholeCamera::pixel_to_normalized(const Eigen::Vector2d& px) const noexcept {
  return undistort(Eigen::Vector2d((px.x() - cx) / fx, (px.y() - cy) / fy));
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& x_cam) const noexcept {
  if (!(x_cam.z() > 1e-9)) return std::nullopt;
  return normalized_to_pixel(Eigen::Vector2d(x_cam.x() / x_cam.z(), x_cam.y() / x_cam.z()));
}

std::optional<Eigen::Vector3d> PinholeCamera::ray(const Eigen::Vector2d& px) const noexcept {
  const auto xn = pixel_to_normalized(px);
  if (!xn) return std::nullopt;
  return Eigen::Vector3d(xn->x(), xn->y(), 1.0).normalized();
}

}  // namespace fabmark::geometry
