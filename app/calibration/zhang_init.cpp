// SPDX-License-Identifier: MIT
#include "app/calibration/zhang_init.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <vector>

namespace fabmark::calibration {
namespace {

// v_ij of Zhang eq. (7), for columns i and j of H (0-based).
Eigen::Matrix<double, 6, 1> v(const Eigen::Matrix3d& h, int i, int j) {
  Eigen::Matrix<double, 6, 1> out;
  out << h(0, i) * h(0, j), h(0, i) * h(1, j) + h(1, i) * h(0, j), h(1, i) * h(1, j),
      h(2, i) * h(0, j) + h(0, i) * h(2, j), h(2, i) * h(1, j) + h(1, i) * h(2, j), h(2, i) * h(2, j);
  return out;
}

// The fifth singular value of the stacked unit-row constraints (the sixth is
// the solution), relative to the largest: when it is small a second direction
// of B is (nearly) free. OpenCV's sample views and tilted synthetic views give
// 0.10-0.14; fronto-parallel views with 0.1 px noise give 0.001.
constexpr double kMinConditioning = 0.01;

}  // namespace

Result<geometry::PinholeCamera> closed_form_intrinsics(std::span<const Eigen::Matrix3d> homographies, int width,
                                                       int height) {
  if (homographies.size() < 3) {
    return Status::error(ErrorCode::invalid_argument,
                         "calibration: %zu views; need at least 3 views of the board (Zhang 2000, sec. 3.1)",
                         homographies.size());
  }
  // Pixels to a frame centred on the image with unit half-width, so the
  // entries of v_ij are of similar size (otherwise the SVD mixes 1 and 1e6).
  const double scale = std::max(width, height) / 2.0;
  Eigen::Matrix3d norm;
  norm << 1 / scale, 0, -width / 2.0 / scale, 0, 1 / scale, -height / 2.0 / scale, 0, 0, 1;

  const auto n = static_cast<Eigen::Index>(homographies.size());
  Eigen::MatrixXd V(2 * n + 1, 6);
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Matrix3d h = norm * homographies[k];
    h /= h.norm();
    V.row(2 * k) = v(h, 0, 1).transpose();                     // eq. (8), h1^T B h2 = 0
    V.row(2 * k + 1) = (v(h, 0, 0) - v(h, 1, 1)).transpose();  // h1^T B h1 = h2^T B h2
  }
  // Zero skew (gamma = 0 <=> B12 = 0), Zhang sec. 3.1 after eq. (9).
  V.row(2 * n) << 0, 1, 0, 0, 0, 0;
  // Unit rows: every constraint counts the same, whatever the view's scale.
  for (Eigen::Index r = 0; r < V.rows(); ++r) V.row(r).normalize();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  if (sv(4) < kMinConditioning * sv(0)) {
    return Status::error(ErrorCode::invalid_argument,
                         "calibration: the %zu views do not determine the intrinsics: the board planes are (nearly) "
                         "parallel, e.g. all fronto-parallel; tilt the board by 20-45 degrees in different directions",
                         homographies.size());
  }
  Eigen::Matrix<double, 6, 1> b = svd.matrixV().col(5);
  if (b(0) < 0) b = -b;  // B = lambda K^-T K^-1 with lambda > 0 has B11 > 0
  const double B11 = b(0), B12 = b(1), B22 = b(2), B13 = b(3), B23 = b(4), B33 = b(5);
  // Zhang Appendix B.
  const double den = B11 * B22 - B12 * B12;
  if (!(B11 > 0) || !(den > 0)) {
    return Status::error(ErrorCode::invalid_argument,
                         "calibration: the views give no positive-definite conic (B11 B22 - B12^2 <= 0); the views "
                         "are too similar or the corners are wrong");
  }
  const double v0 = (B12 * B13 - B11 * B23) / den;
  const double lambda = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11;
  if (!(lambda / B11 > 0)) {
    return Status::error(ErrorCode::invalid_argument,
                         "calibration: the views give a negative focal length squared; the views are too similar or "
                         "the corners are wrong");
  }
  const double alpha = std::sqrt(lambda / B11);
  const double beta = std::sqrt(lambda * B11 / den);
  const double gamma = -B12 * alpha * alpha * beta / lambda;
  const double u0 = gamma * v0 / beta - B13 * alpha * alpha / lambda;

  geometry::PinholeCamera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = alpha * scale;
  cam.fy = beta * scale;
  cam.cx = u0 * scale + width / 2.0;
  cam.cy = v0 * scale + height / 2.0;
  if (!std::isfinite(cam.fx) || !std::isfinite(cam.fy) || !std::isfinite(cam.cx) || !std::isfinite(cam.cy)) {
    return Status::error(ErrorCode::invalid_argument, "calibration: closed-form intrinsics are not finite");
  }
  return cam;
}

geometry::RigidTransform pose_from_homography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& H) {
  const Eigen::Matrix3d a = K.inverse() * H;
  double lambda = 1.0 / a.col(0).norm();
  if (a(2, 2) * lambda < 0) lambda = -lambda;  // t_z > 0: the board is in front of the camera
  const Eigen::Vector3d r1 = lambda * a.col(0), r2 = lambda * a.col(1);
  Eigen::Matrix3d q;
  q.col(0) = r1;
  q.col(1) = r2;
  q.col(2) = r1.cross(r2);
  // Appendix C: R = U V^T from the SVD of Q.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(q, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) = -u.col(2);
    r = u * svd.matrixV().transpose();
  }
  return {r, lambda * a.col(2)};
}

}  // namespace fabmark::calibration
