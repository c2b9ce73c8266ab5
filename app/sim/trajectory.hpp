// SPDX-License-Identifier: MIT
// A pose over time for the virtual rig's object: an oscillation about a centre pose
// plus a steady spin, smooth so a tracker's prediction has something to predict.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "app/geometry/rigid_transform.hpp"

namespace fabmark::sim {

struct Trajectory {
  geometry::RigidTransform centre;                         // model -> IR-left at t = 0
  Eigen::Vector3d amplitude_mm = Eigen::Vector3d::Zero();  // sinusoidal translation per axis
  double period_s = 8.0;
  Eigen::Vector3d spin_axis_model = Eigen::Vector3d::UnitZ();
  double spin_rad_per_s = 0.0;
  double wobble_rad = 0.0;  // tilt about the camera x axis, same period

  // A brisk sway whose centre peaks at `mm_per_s`: amplitudes (40, 10, 20) mm, so
  // the speed peaks at phase 0 at (2 pi / period) sqrt(40^2 + (2 * 10)^2) mm/s and
  // the period follows from it.
  void sway_at(double mm_per_s) {
    amplitude_mm = Eigen::Vector3d(40, 10, 20);
    period_s = 2 * std::numbers::pi * std::sqrt(40.0 * 40.0 + 20.0 * 20.0) / mm_per_s;
  }

  [[nodiscard]] geometry::RigidTransform at(double t) const {
    const double phase = 2 * std::numbers::pi * t / period_s;
    geometry::RigidTransform p;
    const Eigen::Matrix3d spin = geometry::rotation_from_axis_angle(spin_axis_model.normalized() * spin_rad_per_s * t);
    const Eigen::Matrix3d wobble =
        geometry::rotation_from_axis_angle(Eigen::Vector3d(wobble_rad * std::sin(phase), 0, 0));
    p.R = wobble * centre.R * spin;
    p.t = centre.t + Eigen::Vector3d(amplitude_mm.x() * std::sin(phase), amplitude_mm.y() * std::sin(2 * phase),
                                     amplitude_mm.z() * std::cos(phase));
    return p;
  }
};

}  // namespace fabmark::sim
