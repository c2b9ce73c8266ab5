// SPDX-License-Identifier: MIT
#include "app/geometry/rigid_transform.hpp"

namespace fabmark::geometry {

Eigen::Matrix3d rotation_from_axis_angle(const Eigen::Vector3d& axis_angle) noexcept {
  const double angle = axis_angle.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
}

Eigen::Vector3d axis_angle_from_rotation(const Eigen::Matrix3d& R) noexcept {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Result<RigidTransform> fit_rigid(std::span<const Eigen::Vector3d> model, std::span<const Eigen::Vector3d> measured) {
  auto fit = fit_similarity<3>(model, measured, false);
  if (!fit) return fit.status();
  return RigidTransform{fit->R, fit->t};
}

}  // namespace fabmark::geometry
