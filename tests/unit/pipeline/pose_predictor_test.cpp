// SPDX-License-Identifier: MIT
// The loop's pose predictor: exact on the motion it models (constant velocity of
// the centre and constant angular velocity), bounded on noisy poses by the noise
// it is given, and careful where a velocity is not known (the first pose, after a
// gap, past its reach).
#include "app/pipeline/pose_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "app/geometry/rigid_transform.hpp"

namespace fabmark::pipeline {
namespace {

constexpr MonoNs kPeriodNs = 16'666'667;   // 60 Hz
const Eigen::Vector3d kCentre(5, -3, 40);  // the object's centre in the model, mm

// A motion the predictor models exactly: the centre moves at v (mm/s), the object
// turns at w (rad/s, camera frame) about its centre.
struct Motion {
  Eigen::Vector3d centre0{10, 20, 500};
  Eigen::Vector3d v{150, -80, 60};
  Eigen::Vector3d w{0.3, 1.2, -0.5};

  [[nodiscard]] geometry::RigidTransform at(double t) const {
    geometry::RigidTransform p;
    p.R = geometry::rotation_from_axis_angle(w * t) * geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0.1));
    p.t = centre0 + v * t - p.R * kCentre;
    return p;
  }
};

// The time of exposure k, in the same integer nanoseconds the predictor reads.
double at_frame(double k) { return k * static_cast<double>(kPeriodNs) * 1e-9; }

PoseSample sample(const geometry::RigidTransform& p, MonoNs exposure, TrackState state = TrackState::tracking) {
  PoseSample s;
  s.state = state;
  s.exposure_ns = exposure;
  s.set_pose(p);
  return s;
}

// Millimetres between two poses at a point 60 mm from the centre (a marker's reach
// on a 100 mm object): rotation and translation errors in one number.
double error_mm(const geometry::RigidTransform& a, const geometry::RigidTransform& b) {
  const Eigen::Vector3d point = kCentre + Eigen::Vector3d(60, 0, 0);
  return std::max((a.apply(point) - b.apply(point)).norm(), (a.apply(kCentre) - b.apply(kCentre)).norm());
}

PosePredictorConfig config() {
  PosePredictorConfig c;
  c.centre_model = kCentre;
  return c;
}

TEST(PosePredictor, ExactOnConstantLinearAndAngularVelocity) {
  const Motion m;
  PosePredictor p(config());
  for (int k = 0; k < 30; ++k) p.update(sample(m.at(at_frame(k)), k * kPeriodNs));
  // Two periods ahead of the last exposure (a typical exposure -> vblank latency).
  const MonoNs last = 29 * kPeriodNs, show = last + 2 * kPeriodNs;
  const PoseSample out = p.predict(sample(m.at(at_frame(29)), last), show);
  EXPECT_TRUE(out.predicted);
  EXPECT_EQ(out.display_ns, show);
  // The filter's fixed point is the true velocity; what is left is rounding.
  EXPECT_LT(error_mm(out.pose(), m.at(at_frame(31))), 1e-6);
  EXPECT_NEAR((p.velocity_mm_s() - m.v).norm(), 0, 1e-6);
  EXPECT_NEAR((p.angular_velocity_rad_s() - m.w).norm(), 0, 1e-9);
  // Without prediction the same frame is off by the motion over the latency.
  EXPECT_GT(error_mm(m.at(at_frame(29)), m.at(at_frame(31))), 5.0);
}

TEST(PosePredictor, NoisyPosesGiveAnErrorOfTheNoisesOrder) {
  // Tracker-sized noise: 0.1 mm per axis on the centre, 0.02 degrees per axis. The
  // velocity from poses 1/60 s apart carries that noise times 60 (filtered), and
  // two periods of lead multiply it by 1/30 s again: a few times the noise itself.
  const Motion m;
  std::mt19937 rng(7);
  std::normal_distribution<double> mm(0, 0.1), rad(0, 0.02 * std::numbers::pi / 180);
  PosePredictor p(config());
  double worst = 0, sum = 0;
  int n = 0;
  for (int k = 0; k < 240; ++k) {
    geometry::RigidTransform noisy = m.at(at_frame(k));
    noisy.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(rad(rng), rad(rng), rad(rng))) * noisy.R;
    noisy.t += Eigen::Vector3d(mm(rng), mm(rng), mm(rng));
    const PoseSample s = sample(noisy, k * kPeriodNs);
    p.update(s);
    if (k < 20) continue;  // the filter settles
    const double e = error_mm(p.predict(s, (k + 2) * kPeriodNs).pose(), m.at(at_frame(k + 2)));
    worst = std::max(worst, e);
    sum += e;
    ++n;
  }
  EXPECT_LT(sum / n, 1.0);
  EXPECT_LT(worst, 3.0);
}

TEST(PosePredictor, NoVelocityYetAfterAGapOrPastItsReach) {
  const Motion m;
  PosePredictor p(config());
  const PoseSample first = sample(m.at(0), 0);
  p.update(first);
  // One pose gives no velocity: the pose is shown as measured.
  PoseSample out = p.predict(first, 2 * kPeriodNs);
  EXPECT_FALSE(out.predicted);
  EXPECT_LT(error_mm(out.pose(), m.at(0)), 1e-12);
  // After a gap longer than max_gap_s the next pose starts again.
  const MonoNs later = static_cast<MonoNs>(0.5e9);
  p.update(sample(m.at(0.5), later));
  EXPECT_FALSE(p.predict(sample(m.at(0.5), later), later + kPeriodNs).predicted);
  p.update(sample(m.at(0.5 + 1 / 60.0), later + kPeriodNs));
  EXPECT_TRUE(p.predict(sample(m.at(0.5 + 1 / 60.0), later + kPeriodNs), later + 3 * kPeriodNs).predicted);
  // A held pose is predicted too, but never beyond max_lead_s past its exposure.
  const PoseSample held = sample(m.at(0.5 + 1 / 60.0), later + kPeriodNs, TrackState::held);
  const MonoNs far = later + kPeriodNs + static_cast<MonoNs>(2e9);
  const MonoNs reach = later + kPeriodNs + static_cast<MonoNs>(PosePredictorConfig{}.max_lead_s * 1e9);
  EXPECT_LT(error_mm(p.predict(held, far).pose(), p.predict(held, reach).pose()), 1e-9);
  // Poses that are not tracked do not move the filter; lost ones are not predicted.
  const Eigen::Vector3d before = p.velocity_mm_s();
  p.update(sample(m.at(9), later + 2 * kPeriodNs, TrackState::lost));
  EXPECT_EQ(p.velocity_mm_s(), before);
  EXPECT_FALSE(p.predict(sample(m.at(0), 0, TrackState::lost), kPeriodNs).predicted);
}

}  // namespace
}  // namespace fabmark::pipeline
