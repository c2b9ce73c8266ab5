// SPDX-License-Identifier: MIT
#include "app/calibration/bundle.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace fabmark::calibration {
namespace {

constexpr int kCameraParams = 9;  // fx fy cx cy k1 k2 p1 p2 k3
constexpr int kPoseParams = 6;    // rotation increment, translation

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

struct Layout {
  std::vector<int> camera_offset;  // -1 when fixed
  std::vector<int> pose_offset;
  int size = 0;
};

Layout layout(const BundleProblem& p) {
  Layout l;
  for (std::size_t c = 0; c < p.cameras.size(); ++c) {
    const bool fixed = c < p.camera_fixed.size() && p.camera_fixed[c];
    l.camera_offset.push_back(fixed ? -1 : l.size);
    if (!fixed) l.size += kCameraParams;
  }
  for (std::size_t k = 0; k < p.poses.size(); ++k) {
    l.pose_offset.push_back(l.size);
    l.size += kPoseParams;
  }
  return l;
}

// Residual and its Jacobian blocks for one observation.
struct Linearised {
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, kCameraParams> d_camera;
  Eigen::Matrix<double, 2, kPoseParams> d_view;
  Eigen::Matrix<double, 2, kPoseParams> d_rig;
};

bool linearise(const BundleProblem& p, const BundleObservation& o, Linearised& out) {
  const geometry::PinholeCamera& cam = p.cameras[o.camera];
  const geometry::RigidTransform& view = p.poses[o.view_pose];
  const Eigen::Vector3d rx = view.R * o.board_point;
  const Eigen::Vector3d y = rx + view.t;
  Eigen::Vector3d z = y;
  Eigen::Matrix3d dz_dy = Eigen::Matrix3d::Identity();
  Eigen::Vector3d ry = Eigen::Vector3d::Zero();
  if (o.rig_pose >= 0) {
    const geometry::RigidTransform& rig = p.poses[o.rig_pose];
    ry = rig.R * y;
    z = ry + rig.t;
    dz_dy = rig.R;
  }
  if (!(z.z() > 1e-9)) return false;
  const Eigen::Vector2d xn(z.x() / z.z(), z.y() / z.z());
  const Eigen::Vector2d xd = cam.distort(xn);
  out.r = Eigen::Vector2d(cam.fx * xd.x() + cam.cx, cam.fy * xd.y() + cam.cy) - o.pixel;

  Eigen::Matrix<double, 2, 3> dn_dz;
  dn_dz << 1 / z.z(), 0, -xn.x() / z.z(), 0, 1 / z.z(), -xn.y() / z.z();
  const Eigen::Matrix2d f = Eigen::Vector2d(cam.fx, cam.fy).asDiagonal();
  const Eigen::Matrix<double, 2, 3> dpix_dz = f * cam.distort_jacobian(xn) * dn_dz;

  // Intrinsics: u = fx x' + cx with x' from camera_model.hpp's formula.
  const double x = xn.x(), yy = xn.y(), r2 = x * x + yy * yy, r4 = r2 * r2, r6 = r4 * r2;
  out.d_camera.setZero();
  out.d_camera(0, 0) = xd.x();
  out.d_camera(1, 1) = xd.y();
  out.d_camera(0, 2) = 1;
  out.d_camera(1, 3) = 1;
  const double dx[5] = {x * r2, x * r4, 2 * x * yy, r2 + 2 * x * x, x * r6};
  const double dy[5] = {yy * r2, yy * r4, r2 + 2 * yy * yy, 2 * x * yy, yy * r6};
  for (int k = 0; k < 5; ++k) {
    out.d_camera(0, 4 + k) = cam.fx * dx[k];
    out.d_camera(1, 4 + k) = cam.fy * dy[k];
  }
  // Poses, left increments: d(exp([w]x) R a)/dw = -[R a]x at w = 0.
  const Eigen::Matrix<double, 2, 3> dpix_dy = dpix_dz * dz_dy;
  out.d_view.leftCols<3>() = -dpix_dy * skew(rx);
  out.d_view.rightCols<3>() = dpix_dy;
  if (o.rig_pose >= 0) {
    out.d_rig.leftCols<3>() = -dpix_dz * skew(ry);
    out.d_rig.rightCols<3>() = dpix_dz;
  }
  return true;
}

double squared_error(const BundleProblem& p, bool& ok) {
  double sum = 0;
  ok = true;
  for (const auto& o : p.observations) {
    const auto r = reprojection_residual(p, o);
    if (!r) {
      ok = false;
      return 0;
    }
    sum += r->squaredNorm();
  }
  return sum;
}

void apply_step(BundleProblem& p, const Layout& l, const Eigen::VectorXd& delta) {
  for (std::size_t c = 0; c < p.cameras.size(); ++c) {
    const int at = l.camera_offset[c];
    if (at < 0) continue;
    auto& cam = p.cameras[c];
    cam.fx += delta(at + 0);
    cam.fy += delta(at + 1);
    cam.cx += delta(at + 2);
    cam.cy += delta(at + 3);
    cam.distortion.k1 += delta(at + 4);
    cam.distortion.k2 += delta(at + 5);
    cam.distortion.p1 += delta(at + 6);
    cam.distortion.p2 += delta(at + 7);
    cam.distortion.k3 += delta(at + 8);
  }
  for (std::size_t k = 0; k < p.poses.size(); ++k) {
    const int at = l.pose_offset[k];
    auto& pose = p.poses[k];
    pose.R = geometry::rotation_from_axis_angle(delta.segment<3>(at)) * pose.R;
    pose.t += delta.segment<3>(at + 3);
  }
}

}  // namespace

std::optional<Eigen::Vector2d> reprojection_residual(const BundleProblem& problem, const BundleObservation& o) {
  Eigen::Vector3d z = problem.poses[o.view_pose].apply(o.board_point);
  if (o.rig_pose >= 0) z = problem.poses[o.rig_pose].apply(z);
  const auto px = problem.cameras[o.camera].project(z);
  if (!px) return std::nullopt;
  return *px - o.pixel;
}

Result<BundleReport> refine_bundle(BundleProblem& problem, const BundleOptions& options) {
  if (problem.observations.empty()) return Status::error(ErrorCode::invalid_argument, "bundle: no observations");
  const Layout l = layout(problem);
  const double count = static_cast<double>(problem.observations.size());
  bool ok = true;
  double cost = squared_error(problem, ok);
  if (!ok) {
    return Status::error(ErrorCode::invalid_argument,
                         "bundle: a board corner starts behind its camera (bad initial pose)");
  }
  BundleReport report;
  report.initial_rms = std::sqrt(cost / count);
  if (l.size == 0) {
    report.final_rms = report.initial_rms;
    return report;
  }

  Eigen::MatrixXd jtj(l.size, l.size);
  Eigen::VectorXd jtr(l.size);
  double lambda = 1e-3;
  Linearised lin;
  std::vector<int> index;
  Eigen::Matrix<double, 2, Eigen::Dynamic> jrow;
  for (int it = 0; it < options.max_iterations; ++it) {
    report.iterations = it + 1;
    jtj.setZero();
    jtr.setZero();
    for (const auto& o : problem.observations) {
      if (!linearise(problem, o, lin)) {
        return Status::error(ErrorCode::internal, "bundle: a board corner moved behind its camera");
      }
      // Gather the non-zero columns of this observation's two Jacobian rows.
      index.clear();
      jrow.resize(2, kCameraParams + 2 * kPoseParams);
      int cols = 0;
      const auto add = [&](int offset, const auto& block) {
        for (int k = 0; k < block.cols(); ++k) {
          index.push_back(offset + k);
          jrow.col(cols++) = block.col(k);
        }
      };
      if (l.camera_offset[o.camera] >= 0) add(l.camera_offset[o.camera], lin.d_camera);
      add(l.pose_offset[o.view_pose], lin.d_view);
      if (o.rig_pose >= 0) add(l.pose_offset[o.rig_pose], lin.d_rig);
      const auto j = jrow.leftCols(cols);
      const Eigen::MatrixXd local = j.transpose() * j;
      const Eigen::VectorXd g = j.transpose() * lin.r;
      for (int a = 0; a < cols; ++a) {
        jtr(index[a]) += g(a);
        for (int b = 0; b < cols; ++b) jtj(index[a], index[b]) += local(a, b);
      }
    }
    bool accepted = false;
    double new_cost = cost;
    for (int attempt = 0; attempt < 20 && !accepted; ++attempt) {
      Eigen::MatrixXd a = jtj;
      for (int k = 0; k < l.size; ++k) a(k, k) += lambda * std::max(jtj(k, k), 1e-12);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
      if (ldlt.info() != Eigen::Success) {
        return Status::error(ErrorCode::invalid_argument, "bundle: the normal equations are singular");
      }
      const Eigen::VectorXd delta = ldlt.solve(-jtr);
      if (!delta.allFinite()) return Status::error(ErrorCode::invalid_argument, "bundle: the step is not finite");
      BundleProblem trial = problem;
      apply_step(trial, l, delta);
      bool trial_ok = true;
      new_cost = squared_error(trial, trial_ok);
      if (trial_ok && new_cost <= cost) {
        problem = std::move(trial);
        accepted = true;
        lambda = std::max(lambda / 3, 1e-12);
      } else {
        lambda *= 4;
      }
    }
    if (!accepted) break;  // no step lowers the error: at a minimum to machine precision
    const double decrease = cost - new_cost;
    cost = new_cost;
    if (decrease <= options.relative_tolerance * cost) break;
  }
  report.final_rms = std::sqrt(cost / count);
  return report;
}

}  // namespace fabmark::calibration
