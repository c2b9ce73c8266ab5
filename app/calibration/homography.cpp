// SPDX-License-Identifier: MIT
#include "app/calibration/homography.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace fabmark::calibration {
namespace {

// Similarity taking points to centroid 0 and mean distance sqrt(2) (H-Z 4.4.4).
Eigen::Matrix3d normalising_transform(std::span<const Eigen::Vector2d> p) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : p) mean += q;
  mean /= static_cast<double>(p.size());
  double dist = 0;
  for (const auto& q : p) dist += (q - mean).norm();
  dist /= static_cast<double>(p.size());
  const double s = dist > 0 ? std::sqrt(2.0) / dist : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return t;
}

}  // namespace

Result<Eigen::Matrix3d> fit_homography(std::span<const Eigen::Vector2d> src, std::span<const Eigen::Vector2d> dst) {
  if (src.size() != dst.size() || src.size() < 4) {
    return Status::error(ErrorCode::invalid_argument, "homography: need at least 4 point pairs (got %zu and %zu)",
                         src.size(), dst.size());
  }
  const Eigen::Matrix3d ts = normalising_transform(src), td = normalising_transform(dst);
  const auto n = static_cast<Eigen::Index>(src.size());
  Eigen::MatrixXd a(2 * n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d x = ts * src[i].homogeneous();
    const Eigen::Vector3d y = td * dst[i].homogeneous();
    // Two rows of x' cross (H x) = 0 (H-Z eq. 4.3).
    a.row(2 * i) << 0, 0, 0, -x.transpose(), y.y() * x.transpose();
    a.row(2 * i + 1) << x.transpose(), 0, 0, 0, -y.x() * x.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  // A second vanishing singular value means the points do not fix H (collinear).
  if (sv(7) < 1e-9 * sv(0)) {
    return Status::error(ErrorCode::invalid_argument, "homography: points are degenerate (collinear)");
  }
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d out = td.inverse() * hn * ts;
  if (std::abs(out(2, 2)) > 1e-12) out /= out(2, 2);
  if (!out.allFinite()) return Status::error(ErrorCode::internal, "homography: result is not finite");
  return out;
}

}  // namespace fabmark::calibration
