// SPDX-License-Identifier: MIT
#include "app/calibration/camera_calibration.hpp"

#include <cmath>

#include "app/calibration/bundle.hpp"
#include "app/calibration/homography.hpp"
#include "app/calibration/zhang_init.hpp"

namespace fabmark::calibration {
namespace {

Status check_corners(const BoardCorners& corners, BoardSize size, std::size_t view) {
  if (corners.size() != static_cast<std::size_t>(size.corner_count())) {
    return Status::error(ErrorCode::invalid_argument, "calibration: view %zu has %zu corners; a %dx%d board has %d",
                         view, corners.size(), size.columns, size.rows, size.corner_count());
  }
  for (const auto& c : corners) {
    if (!c.allFinite())
      return Status::error(ErrorCode::invalid_argument, "calibration: view %zu: corner not finite", view);
  }
  return Status::ok();
}

std::vector<Eigen::Vector2d> planar(const std::vector<Eigen::Vector3d>& p) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(p.size());
  for (const auto& q : p) out.emplace_back(q.x(), q.y());
  return out;
}

}  // namespace

ViewFit fit_view(const geometry::PinholeCamera& camera, const geometry::RigidTransform& board_to_camera,
                 const BoardCorners& corners, BoardSize size, double square) {
  ViewFit fit;
  fit.board_to_camera = board_to_camera;
  const auto pts = board_points(size, square);
  double sum = 0;
  for (std::size_t k = 0; k < pts.size() && k < corners.size(); ++k) {
    const auto px = camera.project(board_to_camera.apply(pts[k]));
    const Eigen::Vector2d e = px ? Eigen::Vector2d(*px - corners[k]) : Eigen::Vector2d::Constant(NAN);
    fit.residuals.push_back(e);
    sum += e.squaredNorm();
  }
  fit.rms = fit.residuals.empty() ? 0 : std::sqrt(sum / static_cast<double>(fit.residuals.size()));
  return fit;
}

Result<CameraCalibration> calibrate_camera(const std::vector<BoardCorners>& views, BoardSize size, double square,
                                           int width, int height) {
  if (!(square > 0)) return Status::error(ErrorCode::invalid_argument, "calibration: square size must be > 0");
  if (views.size() < 3) {
    return Status::error(ErrorCode::invalid_argument,
                         "calibration: %zu usable views; need at least 3 views of the board", views.size());
  }
  const auto pts3 = board_points(size, square);
  const auto pts2 = planar(pts3);
  std::vector<Eigen::Matrix3d> homographies;
  for (std::size_t v = 0; v < views.size(); ++v) {
    FABMARK_TRY(check_corners(views[v], size, v));
    auto h = fit_homography(pts2, views[v]);
    if (!h) {
      Status s = h.status();
      return s.prefix("calibration: view %zu: ", v);
    }
    homographies.push_back(*h);
  }
  auto init = closed_form_intrinsics(homographies, width, height);
  if (!init) return init.status();

  BundleProblem problem;
  problem.cameras = {*init};
  problem.camera_fixed = {false};
  for (std::size_t v = 0; v < views.size(); ++v) {
    problem.poses.push_back(pose_from_homography(init->K(), homographies[v]));
    for (std::size_t k = 0; k < pts3.size(); ++k) {
      problem.observations.push_back({0, static_cast<int>(v), -1, pts3[k], views[v][k]});
    }
  }
  auto report = refine_bundle(problem, {});
  if (!report) return report.status();

  CameraCalibration out;
  out.camera = problem.cameras[0];
  out.rms = report->final_rms;
  out.iterations = report->iterations;
  const auto& c = out.camera;
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.cx) || !std::isfinite(c.cy)) {
    return Status::error(ErrorCode::invalid_argument, "calibration: refinement diverged (fx %.3g, fy %.3g)", c.fx,
                         c.fy);
  }
  for (std::size_t v = 0; v < views.size(); ++v)
    out.views.push_back(fit_view(c, problem.poses[v], views[v], size, square));
  return out;
}

Result<geometry::RigidTransform> estimate_board_pose(const geometry::PinholeCamera& camera, const BoardCorners& corners,
                                                     BoardSize size, double square) {
  FABMARK_TRY(check_corners(corners, size, 0));
  const auto pts3 = board_points(size, square);
  std::vector<Eigen::Vector2d> normalized;
  for (const auto& c : corners) {
    const auto n = camera.pixel_to_normalized(c);
    if (!n)
      return Status::error(ErrorCode::out_of_range, "board pose: a corner lies outside the invertible lens model");
    normalized.push_back(*n);
  }
  auto h = fit_homography(planar(pts3), normalized);
  if (!h) return h.status();
  BundleProblem problem;
  problem.cameras = {camera};
  problem.camera_fixed = {true};
  problem.poses = {pose_from_homography(Eigen::Matrix3d::Identity(), *h)};
  for (std::size_t k = 0; k < pts3.size(); ++k) problem.observations.push_back({0, 0, -1, pts3[k], corners[k]});
  auto report = refine_bundle(problem, {});
  if (!report) return report.status();
  return problem.poses[0];
}

}  // namespace fabmark::calibration
