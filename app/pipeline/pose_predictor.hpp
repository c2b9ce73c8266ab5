// SPDX-License-Identifier: MIT
// The object's pose predicted to the moment the projector shows the frame. The
// tracker's pose is of the IR exposure; the projection appears one to three
// periods later (the loop measures it: exposure -> vblank), and a hand-held
// object moves millimetres in that time. An alpha-beta filter on SE(3) estimates
// the velocity of the object's centre and the angular velocity from the tracked
// poses; the prediction moves the latest measured pose (not the filtered one,
// which lags) by that velocity to the display time.
//
// alpha-beta: position x and velocity v per axis, the residual r of each new
// measurement against x + v dt corrects x by alpha r and v by (beta / dt) r; the
// rotation likewise with r the rotation vector between measured and predicted.
// beta = alpha^2 / (2 - alpha), the Benedict-Bordner relation (Benedict and
// Bordner 1962), balances noise against lag for a constant-velocity target.
#pragma once

#include <Eigen/Core>

#include "app/markers/layout.hpp"
#include "app/pipeline/stages.hpp"

namespace fabmark::pipeline {

struct PosePredictorConfig {
  // Chosen by measurement (`fabmark bench loop --rate 60 --speed 250`: 60 Hz, two
  // periods exposure -> vblank; with acceleration): mean misregistration when shown
  // 1.44 mm at alpha 0.5, 0.58 at 0.7, 0.37 at 0.8, 0.26 at 0.9, 6.9 without
  // prediction. Higher alphas follow the curving path better and pass more of the
  // tracker's noise on; 0.8 keeps a still object's jitter from 0.1 mm pose noise
  // under 1 mm (pose_predictor_test).
  double alpha = 0.8;
  // Also estimate the acceleration (an alpha-beta-gamma filter, the gains of Gray
  // and Murray 1993: beta = 2 (2 - alpha) - 4 sqrt(1 - alpha), gamma = beta^2 /
  // (2 alpha)) and predict with it: a swaying object's path curves within the
  // latency, which a constant velocity misses by a t^2 / 2.
  bool acceleration = true;
  // ... while tracked poses come at most this far apart: from sparser poses (the
  // virtual rig rendering on a CPU gives 10-17 a second) the acceleration is mostly
  // noise, and over a 100 ms lead a t^2 / 2 carries it tens of millimetres.
  double max_acceleration_interval_s = 0.05;
  // Filtered velocity is forgotten after a gap this long between tracked poses
  // (tracking lost or frames dropped): the object may have stopped or turned.
  double max_gap_s = 0.25;
  // Predictions reach at most this far past the exposure: beyond it a velocity
  // estimate is worth less than the pose itself (a held pose, its object lost,
  // stops moving here).
  double max_lead_s = 0.2;
  // The point whose velocity is filtered (model mm): the object's centre, so that
  // a turn about the centre is not read as a translation of the model's origin.
  Eigen::Vector3d centre_model = Eigen::Vector3d::Zero();
};

class PosePredictor {
 public:
  explicit PosePredictor(const PosePredictorConfig& config = {});

  // A tracked pose (state tracking), in exposure order; others are ignored.
  void update(const PoseSample& measured) noexcept;
  // `measured` (tracking, or held: the last tracked pose shown again while no new
  // one came) moved by the filtered velocity from its exposure to `at_ns`; the pose
  // unchanged (predicted = false) until two poses gave a velocity.
  [[nodiscard]] PoseSample predict(const PoseSample& measured, MonoNs at_ns) const noexcept;
  void reset() noexcept { poses_ = 0; }

  [[nodiscard]] const Eigen::Vector3d& velocity_mm_s() const noexcept { return v_; }
  [[nodiscard]] const Eigen::Vector3d& angular_velocity_rad_s() const noexcept { return w_; }

 private:
  PosePredictorConfig config_;
  double beta_, gamma_;
  int poses_ = 0;
  MonoNs last_ns_ = 0;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();  // centre, IR-left mm
  Eigen::Vector3d a_ = Eigen::Vector3d::Zero();                                // mm/s^2 (acceleration on)
  Eigen::Matrix3d r_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_ = Eigen::Vector3d::Zero();   // rad/s, IR-left frame
  Eigen::Vector3d wa_ = Eigen::Vector3d::Zero();  // rad/s^2 (acceleration on)
};

}  // namespace fabmark::pipeline
