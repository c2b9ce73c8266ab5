// SPDX-License-Identifier: MIT
#include "app/registration/motion_prior.hpp"

namespace fabmark::registration {

void MotionPrior::found(const geometry::RigidTransform& pose, std::int64_t time) noexcept {
  if (poses_ > 0 && time <= last_time_) poses_ = 0;  // out of order: start again from this one
  previous_ = last_;
  previous_time_ = last_time_;
  last_ = pose;
  last_time_ = time;
  poses_ = poses_ > 0 ? 2 : 1;
}

geometry::RigidTransform MotionPrior::predict(std::int64_t time) const noexcept {
  if (poses_ < 2 || time <= last_time_) return last_;
  const auto interval = static_cast<double>(last_time_ - previous_time_);
  const double u = static_cast<double>(time - last_time_) / interval;  // intervals ahead
  if (u > kMaxGapIntervals) return last_;
  // The rotation from the previous pose to the last, as a rotation vector in the
  // camera frame, applied u times more; the centre moved along its chord u times.
  const Eigen::Vector3d turn = geometry::axis_angle_from_rotation(last_.R * previous_.R.transpose());
  const Eigen::Vector3d c_last = last_.apply(centre_), c_previous = previous_.apply(centre_);
  geometry::RigidTransform p;
  p.R = geometry::rotation_from_axis_angle(u * turn) * last_.R;
  p.t = c_last + u * (c_last - c_previous) - p.R * centre_;
  return p;
}

}  // namespace fabmark::registration
