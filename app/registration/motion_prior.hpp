// SPDX-License-Identifier: MIT
// Where the tracker looks for the object in the next IR pair. Tracking searches
// for each marker within a gate round its predicted image (RegistrationConfig::
// track_gate_px, 12 px); predicted from the last pose alone, a hand-held object
// at 0.25 m/s (4.2 mm a pair at 60 Hz, about 9 px at 850 mm) leaves the gate on
// curves and every pair falls back to full identification, which a view of few
// markers can leave ambiguous (measured: `eval compensation` at 0.25 m/s tracked 0
// of 180 pairs, found a pose in 60 %). With the last two poses' velocity the
// residual is the acceleration's: 1.6 m/s^2 round a 40 mm circle moves the object
// 0.4 mm off a constant-velocity path in 1/60 s.
//
// Constant velocity of the object's centre and constant angular velocity about it,
// from the last two poses found in consecutive pairs. This is the search's prior,
// not the display's prediction (pipeline/pose_predictor.hpp filters many poses to
// reach a vblank tens of ms ahead): two poses are enough to put a gate of 12 px
// round each marker, and a wrong prior costs only a full identification.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "app/geometry/rigid_transform.hpp"

namespace fabmark::registration {

class MotionPrior {
 public:
  // `centre_model`: the point whose velocity is extrapolated (the layout's centroid),
  // so a turn about the object's middle is not read as a translation of its origin.
  explicit MotionPrior(const Eigen::Vector3d& centre_model = Eigen::Vector3d::Zero()) noexcept
      : centre_(centre_model) {}

  // The outcome of the pair exposed at `time` (any monotonic unit: ns, or a pair
  // counter). A miss forgets the velocity: the object may have stopped or turned.
  void found(const geometry::RigidTransform& pose, std::int64_t time) noexcept;
  void missed() noexcept { poses_ = 0; }
  // A pair's answer: found with `pose` when `ok`, else missed.
  void observe(bool ok, const geometry::RigidTransform& pose, std::int64_t time) noexcept {
    if (ok) {
      found(pose, time);
    } else {
      missed();
    }
  }

  [[nodiscard]] bool has_pose() const noexcept { return poses_ > 0; }
  // The pose expected at `time`: the last one moved by the velocity of the last two,
  // or the last one unchanged when there is no velocity (one pose, a time not after
  // the last, or a gap over kMaxGapIntervals of the last interval, whose velocity
  // is stale). Meaningful only when has_pose().
  [[nodiscard]] geometry::RigidTransform predict(std::int64_t time) const noexcept;

  // A pair that comes more than this many intervals after the last pose is not
  // extrapolated to (a dropped frame or two is, a long gap is not).
  static constexpr double kMaxGapIntervals = 3.0;

 private:
  Eigen::Vector3d centre_;
  int poses_ = 0;
  geometry::RigidTransform last_, previous_;
  std::int64_t last_time_ = 0, previous_time_ = 0;
};

}  // namespace fabmark::registration
