// SPDX-License-Identifier: MIT
#include "app/pipeline/pose_predictor.hpp"

#include <algorithm>
#include <cmath>

#include "app/geometry/rigid_transform.hpp"

namespace fabmark::pipeline {

PosePredictor::PosePredictor(const PosePredictorConfig& config)
    : config_(config),
      beta_(config.acceleration ? 2 * (2 - config.alpha) - 4 * std::sqrt(1 - config.alpha)
                                : config.alpha * config.alpha / (2.0 - config.alpha)),
      gamma_(config.acceleration ? beta_ * beta_ / (2 * config.alpha) : 0.0) {}

void PosePredictor::update(const PoseSample& measured) noexcept {
  if (measured.state != TrackState::tracking) return;
  const geometry::RigidTransform z = measured.pose();
  const Eigen::Vector3d centre = z.apply(config_.centre_model);
  const double dt = static_cast<double>(measured.exposure_ns - last_ns_) * 1e-9;
  if (poses_ == 0 || dt <= 0 || dt > config_.max_gap_s) {
    if (poses_ > 0 && dt <= 0) return;  // not newer than the last: a repeat
    x_ = centre;
    r_ = z.R;
    v_.setZero();
    w_.setZero();
    a_.setZero();
    wa_.setZero();
    poses_ = 1;
    last_ns_ = measured.exposure_ns;
    return;
  }
  if (poses_ == 1) {  // the first velocity: the difference of two poses
    v_ = (centre - x_) / dt;
    w_ = geometry::axis_angle_from_rotation(z.R * r_.transpose()) / dt;
    x_ = centre;
    r_ = z.R;
  } else {
    const Eigen::Vector3d x_pred = x_ + v_ * dt + 0.5 * a_ * dt * dt;
    const Eigen::Matrix3d r_pred = geometry::rotation_from_axis_angle(w_ * dt + 0.5 * wa_ * dt * dt) * r_;
    const Eigen::Vector3d dx = centre - x_pred;
    const Eigen::Vector3d dr = geometry::axis_angle_from_rotation(z.R * r_pred.transpose());
    x_ = x_pred + config_.alpha * dx;
    v_ += a_ * dt + (beta_ / dt) * dx;
    r_ = geometry::rotation_from_axis_angle(config_.alpha * dr) * r_pred;
    w_ += wa_ * dt + (beta_ / dt) * dr;
    if (config_.acceleration && dt <= config_.max_acceleration_interval_s) {
      a_ += (2 * gamma_ / (dt * dt)) * dx;
      wa_ += (2 * gamma_ / (dt * dt)) * dr;
    } else {  // poses too sparse for a second derivative: constant velocity
      a_.setZero();
      wa_.setZero();
    }
  }
  poses_ = 2;
  last_ns_ = measured.exposure_ns;
}

PoseSample PosePredictor::predict(const PoseSample& measured, MonoNs at_ns) const noexcept {
  PoseSample out = measured;
  out.display_ns = at_ns;
  if (poses_ < 2 || (measured.state != TrackState::tracking && measured.state != TrackState::held)) return out;
  const double lead = std::clamp(static_cast<double>(at_ns - measured.exposure_ns) * 1e-9, 0.0, config_.max_lead_s);
  const geometry::RigidTransform z = measured.pose();
  geometry::RigidTransform p;
  p.R = geometry::rotation_from_axis_angle(w_ * lead + 0.5 * wa_ * lead * lead) * z.R;
  // The centre moves with v (and a); the origin follows from the turned centre.
  const Eigen::Vector3d centre = z.apply(config_.centre_model) + v_ * lead + 0.5 * a_ * lead * lead;
  p.t = centre - p.R * config_.centre_model;
  out.set_pose(p);
  out.predicted = true;
  return out;
}

}  // namespace fabmark::pipeline
