// SPDX-License-Identifier: MIT
// Rigid transforms (pose = model -> IR-left camera: X_cam = R X_model + t, mm) and
// the least-squares similarity fit of Umeyama (1991), TPAMI 13(4):376-380, eqs.
// (38)-(42): SVD of the cross-covariance with the S = diag(1,..,-1) guard, so a
// reflection is never returned. Fixed-size, so the fit allocates nothing.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <span>

#include "platform/status.hpp"

namespace fabmark::geometry {

struct RigidTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& x) const noexcept { return R * x + t; }
  [[nodiscard]] RigidTransform inverse() const noexcept { return {R.transpose(), -(R.transpose() * t)}; }
  // (a * b).apply(x) == a.apply(b.apply(x))
  friend RigidTransform operator*(const RigidTransform& a, const RigidTransform& b) noexcept {
    return {a.R * b.R, a.R * b.t + a.t};
  }
  // Angle of the relative rotation between two transforms, radians.
  [[nodiscard]] double rotation_angle_to(const RigidTransform& other) const noexcept {
    const double c = ((R.transpose() * other.R).trace() - 1.0) / 2.0;
    return std::acos(std::clamp(c, -1.0, 1.0));
  }
};

// Rotation from an axis-angle vector (direction = axis, norm = angle in radians).
Eigen::Matrix3d rotation_from_axis_angle(const Eigen::Vector3d& axis_angle) noexcept;
Eigen::Vector3d axis_angle_from_rotation(const Eigen::Matrix3d& R) noexcept;

template <int D>
struct Similarity {
  Eigen::Matrix<double, D, D> R = Eigen::Matrix<double, D, D>::Identity();
  Eigen::Matrix<double, D, 1> t = Eigen::Matrix<double, D, 1>::Zero();
  double scale = 1.0;
  double mean_squared_error = 0.0;  // Umeyama's e^2 = (1/n) sum |y - (c R x + t)|^2
};

// Finds c, R, t minimising (1/n) sum |dst_i - (c R src_i + t)|^2. With
// with_scale = false, c = 1 (Kabsch). Needs at least D non-degenerate points.
template <int D>
Result<Similarity<D>> fit_similarity(std::span<const Eigen::Matrix<double, D, 1>> src,
                                     std::span<const Eigen::Matrix<double, D, 1>> dst, bool with_scale) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  if (src.size() != dst.size()) {
    return Status::error(ErrorCode::invalid_argument, "rigid fit: %zu source points but %zu destination points",
                         src.size(), dst.size());
  }
  if (src.size() < static_cast<std::size_t>(D)) {
    return Status::error(ErrorCode::invalid_argument, "rigid fit: %zu points; need at least %d", src.size(), D);
  }
  const double n = static_cast<double>(src.size());
  Vec mu_x = Vec::Zero(), mu_y = Vec::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (!src[i].allFinite() || !dst[i].allFinite()) {
      return Status::error(ErrorCode::invalid_argument, "rigid fit: point %zu is not finite", i);
    }
    mu_x += src[i];
    mu_y += dst[i];
  }
  mu_x /= n;
  mu_y /= n;
  double sigma_x2 = 0, sigma_y2 = 0;
  Mat sigma_xy = Mat::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Vec dx = src[i] - mu_x, dy = dst[i] - mu_y;
    sigma_x2 += dx.squaredNorm();
    sigma_y2 += dy.squaredNorm();
    sigma_xy += dy * dx.transpose();
  }
  sigma_x2 /= n;
  sigma_y2 /= n;
  sigma_xy /= n;
  if (sigma_x2 < 1e-18) return Status::error(ErrorCode::invalid_argument, "rigid fit: all source points coincide");

  const Eigen::JacobiSVD<Mat> svd(sigma_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec d = svd.singularValues();
  // Rank D-1 is still a unique rotation (planar points in 3-D); less is degenerate.
  int rank = 0;
  for (int i = 0; i < D; ++i) rank += d(i) > 1e-12 * std::max(d(0), 1e-300) ? 1 : 0;
  if (rank < D - 1)
    return Status::error(ErrorCode::invalid_argument, "rigid fit: points are collinear (rank %d)", rank);

  Vec s = Vec::Ones();
  const Mat U = svd.matrixU(), V = svd.matrixV();
  if (rank == D) {
    if (sigma_xy.determinant() < 0) s(D - 1) = -1;  // eq. (39)
  } else if (U.determinant() * V.determinant() < 0) {
    s(D - 1) = -1;  // eq. (43)
  }
  Similarity<D> out;
  out.R = U * s.asDiagonal() * V.transpose();
  out.scale = with_scale ? (d.cwiseProduct(s)).sum() / sigma_x2 : 1.0;  // eq. (42)
  out.t = mu_y - out.scale * out.R * mu_x;                              // eq. (41)
  double e2 = 0;
  for (std::size_t i = 0; i < src.size(); ++i) e2 += (dst[i] - (out.scale * out.R * src[i] + out.t)).squaredNorm();
  out.mean_squared_error = e2 / n;
  return out;
}

// Pose of a model from matched model and measured 3-D points (no scale).
Result<RigidTransform> fit_rigid(std::span<const Eigen::Vector3d> model, std::span<const Eigen::Vector3d> measured);

}  // namespace fabmark::geometry
