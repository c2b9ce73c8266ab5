// SPDX-License-Identifier: MIT
#include "app/registration/pose_refinement.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>

namespace fabmark::registration {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat23 = Eigen::Matrix<double, 2, 3>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Pixel and d(pixel)/d(X_cam) of a camera-frame point; false behind the camera.
bool project_with_jacobian(const geometry::PinholeCamera& cam, const Eigen::Vector3d& X, Eigen::Vector2d& px,
                           Mat23& J) {
  if (!(X.z() > 1e-6)) return false;
  const double iz = 1.0 / X.z();
  const Eigen::Vector2d xn(X.x() * iz, X.y() * iz);
  px = cam.normalized_to_pixel(xn);
  Mat23 dxn;
  dxn << iz, 0, -X.x() * iz * iz, 0, iz, -X.y() * iz * iz;
  const Eigen::Matrix2d D = cam.distort_jacobian(xn);
  J = Eigen::DiagonalMatrix<double, 2>(cam.fx, cam.fy) * D * dxn;
  return true;
}

struct Cost {
  double sum_sq = 0;
  int residuals = 0;
  double left_sum = 0;
  int left_count = 0;
};

// Accumulates the normal equations (if H is given) and the cost at a pose.
Cost accumulate(const geometry::StereoPair& pair, std::span<const MarkerObservation> obs,
                const geometry::RigidTransform& T, Mat6* H, Vec6* g) {
  Cost c;
  const Eigen::Matrix3d& Rrl = pair.right_from_left.R;
  for (const auto& o : obs) {
    const Eigen::Vector3d Xl = T.apply(o.model);
    // d(X_left)/d(w, tau) = [-[X_left]x  I]
    Eigen::Matrix<double, 3, 6> dX;
    dX.leftCols<3>() = -skew(Xl);
    dX.rightCols<3>().setIdentity();
    Eigen::Vector2d px;
    Mat23 J;
    if (o.has_left && project_with_jacobian(pair.left, Xl, px, J)) {
      const Eigen::Vector2d r = px - o.px_left;
      c.sum_sq += r.squaredNorm();
      c.residuals += 2;
      c.left_sum += r.norm();
      ++c.left_count;
      if (H) {
        const Eigen::Matrix<double, 2, 6> A = J * dX;
        *H += A.transpose() * A;
        *g += A.transpose() * r;
      }
    }
    if (o.has_right) {
      const Eigen::Vector3d Xr = Rrl * Xl + pair.right_from_left.t;
      if (project_with_jacobian(pair.right, Xr, px, J)) {
        const Eigen::Vector2d r = px - o.px_right;
        c.sum_sq += r.squaredNorm();
        c.residuals += 2;
        if (H) {
          const Eigen::Matrix<double, 2, 6> A = J * Rrl * dX;
          *H += A.transpose() * A;
          *g += A.transpose() * r;
        }
      }
    }
  }
  return c;
}

RefinedPose summarise(const geometry::RigidTransform& T, const Cost& c) {
  RefinedPose out;
  out.pose = T;
  out.rms_px = c.residuals > 0 ? std::sqrt(c.sum_sq / (0.5 * c.residuals)) : 0;
  out.left_mean_px = c.left_count > 0 ? c.left_sum / c.left_count : 0;
  return out;
}

}  // namespace

RefinedPose evaluate_pose(const geometry::StereoPair& pair, std::span<const MarkerObservation> observations,
                          const geometry::RigidTransform& pose) {
  return summarise(pose, accumulate(pair, observations, pose, nullptr, nullptr));
}

RefinedPose refine_pose(const geometry::StereoPair& pair, std::span<const MarkerObservation> observations,
                        const geometry::RigidTransform& initial, int max_iterations) {
  geometry::RigidTransform T = initial;
  double lambda = 1e-4;
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  Cost cost = accumulate(pair, observations, T, &H, &g);
  int it = 0;
  bool converged = false;
  for (; it < max_iterations && cost.residuals >= 6; ++it) {
    Mat6 A = H;
    A.diagonal() += lambda * H.diagonal().cwiseMax(1e-9);
    const Vec6 delta = -A.ldlt().solve(g);
    if (!delta.allFinite()) break;
    const Eigen::Matrix3d dR = geometry::rotation_from_axis_angle(delta.head<3>());
    const geometry::RigidTransform candidate{dR * T.R, dR * T.t + delta.tail<3>()};
    Mat6 H2 = Mat6::Zero();
    Vec6 g2 = Vec6::Zero();
    const Cost c2 = accumulate(pair, observations, candidate, &H2, &g2);
    if (c2.residuals == cost.residuals && c2.sum_sq <= cost.sum_sq) {
      const bool small = delta.head<3>().norm() < 1e-9 && delta.tail<3>().norm() < 1e-7;
      T = candidate;
      cost = c2;
      H = H2;
      g = g2;
      lambda = std::max(1e-9, lambda * 0.3);
      if (small) {
        converged = true;
        break;
      }
    } else {
      lambda *= 10;
      if (lambda > 1e6) break;
    }
  }
  RefinedPose out = summarise(T, cost);
  out.iterations = it;
  out.converged = converged || it < max_iterations;
  return out;
}

Eigen::Vector3d observed_centroid(std::span<const MarkerObservation> observations) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& o : observations) c += o.model;
  return observations.empty() ? c : Eigen::Vector3d(c / static_cast<double>(observations.size()));
}

PoseUncertainty pose_uncertainty(const geometry::StereoPair& pair, std::span<const MarkerObservation> observations,
                                 const geometry::RigidTransform& pose, double min_noise_px, double radius_mm) {
  PoseUncertainty u;
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  const Cost c = accumulate(pair, observations, pose, &H, &g);
  // The residuals' own noise estimate (6 parameters fitted), never below the
  // detector's: a fit with as many unknowns as it has freedom leaves no residual.
  const double fitted = c.residuals > 6 ? std::sqrt(c.sum_sq / (c.residuals - 6)) : 0;
  u.noise_px = std::max(fitted, min_noise_px);
  // Parameters about the centroid c (IR-left frame): (w, tau) = M (w, tau') with
  // tau = tau' + [c]x w, M = [I 0; [c]x I]; the residuals' Jacobian in the new
  // parameters is J M, so their normal matrix is M^T H M.
  const Eigen::Vector3d centroid = pose.apply(observed_centroid(observations));
  Mat6 M = Mat6::Identity();
  M.block<3, 3>(3, 0) = skew(centroid);
  const Mat6 Hc = M.transpose() * H * M;
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(Hc);
  const double largest = eig.eigenvalues().maxCoeff();
  if (c.residuals < 6 || !(eig.eigenvalues().minCoeff() > 1e-12 * largest)) {
    u.degenerate = true;
    u.rotation_deg = u.translation_mm = u.displacement_mm = std::numeric_limits<double>::infinity();
    return u;
  }
  const Mat6 cov = u.noise_px * u.noise_px * eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                   eig.eigenvectors().transpose();
  const Eigen::Matrix3d cw = cov.topLeftCorner<3, 3>(), ct = cov.bottomRightCorner<3, 3>();
  const double rotation_rad = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cw).eigenvalues().maxCoeff());
  u.translation_mm = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ct).eigenvalues().maxCoeff());
  u.rotation_deg = rotation_rad * 180.0 / std::numbers::pi;
  u.displacement_mm = u.translation_mm + rotation_rad * radius_mm;
  return u;
}

}  // namespace fabmark::registration
