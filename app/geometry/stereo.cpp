// SPDX-License-Identifier: MIT
#include "app/geometry/stereo.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>

namespace fabmark::geometry {
namespace {

// Residuals (4) of a left-frame point against the two observations.
bool residuals(const StereoPair& pair, const Eigen::Vector3d& x, const Eigen::Vector2d& pl, const Eigen::Vector2d& pr,
               Eigen::Vector4d& r) {
  const auto ql = pair.left.project(x);
  const auto qr = pair.right.project(pair.right_from_left.apply(x));
  if (!ql || !qr) return false;
  r.head<2>() = *ql - pl;
  r.tail<2>() = *qr - pr;
  return true;
}

}  // namespace

Result<Triangulation> triangulate(const StereoPair& pair, const Eigen::Vector2d& px_left,
                                  const Eigen::Vector2d& px_right, int refine_iterations) {
  const auto nl = pair.left.pixel_to_normalized(px_left);
  const auto nr = pair.right.pixel_to_normalized(px_right);
  if (!nl || !nr) return Status::error(ErrorCode::out_of_range, "triangulate: pixel outside the invertible lens model");

  // DLT: x ~ P X with P_left = [I | 0], P_right = [R | t] on normalised coordinates.
  Eigen::Matrix<double, 3, 4> pl = Eigen::Matrix<double, 3, 4>::Zero();
  pl.leftCols<3>().setIdentity();
  Eigen::Matrix<double, 3, 4> pr;
  pr.leftCols<3>() = pair.right_from_left.R;
  pr.col(3) = pair.right_from_left.t;
  Eigen::Matrix4d a;
  a.row(0) = nl->x() * pl.row(2) - pl.row(0);
  a.row(1) = nl->y() * pl.row(2) - pl.row(1);
  a.row(2) = nr->x() * pr.row(2) - pr.row(0);
  a.row(3) = nr->y() * pr.row(2) - pr.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h(3)) < 1e-15) return Status::error(ErrorCode::out_of_range, "triangulate: rays are parallel");
  Eigen::Vector3d x = h.head<3>() / h(3);
  if (x.z() <= 0 || pair.right_from_left.apply(x).z() <= 0) {
    return Status::error(ErrorCode::out_of_range, "triangulate: point lies behind a camera");
  }

  Eigen::Vector4d r;
  if (!residuals(pair, x, px_left, px_right, r)) {
    return Status::error(ErrorCode::out_of_range, "triangulate: point does not project");
  }
  for (int it = 0; it < refine_iterations; ++it) {
    // Central differences; step relative to depth keeps them well conditioned.
    const double step = 1e-6 * std::max(1.0, x.norm());
    Eigen::Matrix<double, 4, 3> j;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d xp = x, xm = x;
      xp(k) += step;
      xm(k) -= step;
      Eigen::Vector4d rp, rm;
      if (!residuals(pair, xp, px_left, px_right, rp) || !residuals(pair, xm, px_left, px_right, rm)) break;
      j.col(k) = (rp - rm) / (2 * step);
    }
    const Eigen::Vector3d dx = (j.transpose() * j).ldlt().solve(-j.transpose() * r);
    if (!dx.allFinite()) break;
    Eigen::Vector4d r_new;
    if (!residuals(pair, x + dx, px_left, px_right, r_new) || r_new.squaredNorm() > r.squaredNorm()) break;
    x += dx;
    r = r_new;
    if (dx.norm() < 1e-9 * x.norm()) break;
  }
  Triangulation out;
  out.point_left = x;
  out.left_error_px = r.head<2>().norm();
  out.right_error_px = r.tail<2>().norm();
  out.reprojection_px = std::sqrt(r.squaredNorm() / 2.0);
  return out;
}

double epipolar_distance_px(const StereoPair& pair, const Eigen::Vector2d& left_normalized,
                            const Eigen::Vector2d& right_normalized) noexcept {
  // Essential matrix E = [t]x R maps a left point to its epipolar line in the right.
  const Eigen::Vector3d& t = pair.right_from_left.t;
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Vector3d line = tx * pair.right_from_left.R * left_normalized.homogeneous();
  const double n = line.head<2>().norm();
  if (n < 1e-15) return 0;
  return std::abs(line.dot(right_normalized.homogeneous())) / n * 0.5 * (pair.right.fx + pair.right.fy);
}

}  // namespace fabmark::geometry
