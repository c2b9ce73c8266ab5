// SPDX-License-Identifier: MIT
#include "app/calibration/stereo_calibration.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "app/calibration/bundle.hpp"

namespace fabmark::calibration {
namespace {

// Starting relative pose: each view gives one (R2 R1^T, t2 - R2 R1^T t1); the
// rotations are averaged as sign-aligned unit quaternions (the chordal mean,
// fine for estimates a fraction of a degree apart) and the translations by
// their per-axis median, which ignores a view whose pose flipped.
geometry::RigidTransform initial_relative_pose(const std::vector<geometry::RigidTransform>& first,
                                               const std::vector<geometry::RigidTransform>& second) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  std::vector<double> tx, ty, tz;
  Eigen::Quaterniond ref;
  for (std::size_t v = 0; v < first.size(); ++v) {
    const Eigen::Matrix3d r = second[v].R * first[v].R.transpose();
    const Eigen::Vector3d t = second[v].t - r * first[v].t;
    Eigen::Quaterniond q(r);
    if (v == 0) ref = q;
    if (q.dot(ref) < 0) q.coeffs() = -q.coeffs();
    sum += q.coeffs();
    tx.push_back(t.x());
    ty.push_back(t.y());
    tz.push_back(t.z());
  }
  const auto median = [](std::vector<double> a) {
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    return a[a.size() / 2];
  };
  Eigen::Quaterniond mean;
  mean.coeffs() = sum.normalized();
  return {mean.toRotationMatrix(), Eigen::Vector3d(median(tx), median(ty), median(tz))};
}

}  // namespace

Result<StereoCalibration> calibrate_stereo(const geometry::PinholeCamera& first, const geometry::PinholeCamera& second,
                                           const std::vector<StereoView>& views, BoardSize size, double square,
                                           StereoIntrinsics intrinsics) {
  const std::size_t need = intrinsics == StereoIntrinsics::fixed ? 1 : 3;
  if (views.size() < need) {
    return Status::error(ErrorCode::invalid_argument,
                         "stereo calibration: %zu views with the board in both cameras; need at least %zu",
                         views.size(), need);
  }
  std::vector<geometry::RigidTransform> in_first, in_second;
  for (std::size_t v = 0; v < views.size(); ++v) {
    auto a = estimate_board_pose(first, views[v].first, size, square);
    auto b = estimate_board_pose(second, views[v].second, size, square);
    if (!a || !b) {
      Status s = a ? b.status() : a.status();
      return s.prefix("stereo calibration: view %zu: ", v);
    }
    in_first.push_back(*a);
    in_second.push_back(*b);
  }

  // Poses: 0 = second-from-first, 1.. = board -> first camera per view.
  BundleProblem problem;
  problem.cameras = {first, second};
  const bool fixed = intrinsics == StereoIntrinsics::fixed;
  problem.camera_fixed = {fixed, fixed};
  problem.poses.push_back(initial_relative_pose(in_first, in_second));
  const auto pts = board_points(size, square);
  for (std::size_t v = 0; v < views.size(); ++v) {
    problem.poses.push_back(in_first[v]);
    const int pose = static_cast<int>(v) + 1;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      problem.observations.push_back({0, pose, -1, pts[k], views[v].first[k]});
      problem.observations.push_back({1, pose, 0, pts[k], views[v].second[k]});
    }
  }
  auto report = refine_bundle(problem, {});
  if (!report) {
    Status s = report.status();
    return s.prefix("stereo calibration: ");
  }
  StereoCalibration out;
  out.pair.left = problem.cameras[0];
  out.pair.right = problem.cameras[1];
  out.pair.right_from_left = problem.poses[0];
  out.rms = report->final_rms;
  out.iterations = report->iterations;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const auto a = fit_view(out.pair.left, problem.poses[v + 1], views[v].first, size, square);
    const auto b = fit_view(out.pair.right, problem.poses[0] * problem.poses[v + 1], views[v].second, size, square);
    out.view_rms.push_back(std::sqrt((a.rms * a.rms + b.rms * b.rms) / 2));
  }
  return out;
}

}  // namespace fabmark::calibration
