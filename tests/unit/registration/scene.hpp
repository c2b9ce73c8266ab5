// SPDX-License-Identifier: MIT
// Test scenes for registration: a converging stereo pair like the paper's rig
// (two 1280x960 IR cameras, 150 mm apart, verged on a point 500 mm ahead) and
// layouts rendered into it as marker charts.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"
#include "app/markers/layout.hpp"
#include "app/markers/marker_chart.hpp"

namespace fabmark::registration::test {

inline geometry::StereoPair paper_like_pair() {
  geometry::StereoPair pair;
  pair.left.fx = pair.left.fy = 1400;
  pair.left.distortion.k1 = -0.05;
  pair.right = pair.left;
  // Right camera centre at (150, 0, 0) in the left frame, yawed to look at (75, 0, 500)
  // like the left (which is yawed by the same angle the other way: kept ideal here).
  const double yaw = -2 * std::atan(75.0 / 500.0);
  const Eigen::Matrix3d R_left_right = geometry::rotation_from_axis_angle(Eigen::Vector3d(0, yaw, 0));
  const Eigen::Vector3d C(150, 0, 0);
  pair.right_from_left.R = R_left_right.transpose();
  pair.right_from_left.t = -(R_left_right.transpose() * C);
  return pair;
}

struct StereoImages {
  cv::Mat left, right;
};

inline StereoImages render(const geometry::StereoPair& pair, const geometry::RigidTransform& pose,
                           const markers::MarkerLayout& layout, const markers::MarkerTexture& texture,
                           markers::ChartLighting lighting = {}) {
  StereoImages out;
  markers::render_layout_chart(pair.left, pose, layout, texture, lighting, out.left);
  lighting.seed += 1000;
  markers::render_layout_chart(pair.right, pair.right_from_left * pose, layout, texture, lighting, out.right);
  return out;
}

// Several layouts, each at its own pose, in one chart per camera (no occlusion
// between them: place them side by side).
inline StereoImages render_objects(const geometry::StereoPair& pair, std::span<const geometry::RigidTransform> poses,
                                   std::span<const markers::MarkerLayout> layouts,
                                   const markers::MarkerTexture& texture, markers::ChartLighting lighting = {}) {
  std::vector<markers::MarkerPlacement> left, right;
  for (std::size_t k = 0; k < layouts.size() && k < poses.size(); ++k) {
    for (const auto& m : layouts[k].markers) {
      for (int cam = 0; cam < 2; ++cam) {
        const geometry::RigidTransform to = cam == 0 ? poses[k] : pair.right_from_left * poses[k];
        markers::MarkerPlacement p = m;
        p.centre = to.apply(m.centre);
        p.normal = to.R * m.normal;
        p.tangent = to.R * m.tangent;
        (cam == 0 ? left : right).push_back(p);
      }
    }
  }
  StereoImages out;
  markers::render_marker_chart(pair.left, left, texture, lighting, out.left);
  lighting.seed += 1000;
  markers::render_marker_chart(pair.right, right, texture, lighting, out.right);
  return out;
}

// Mean distance between layout marker centres under the true and estimated poses.
inline double marker_position_error_mm(const markers::MarkerLayout& layout, const geometry::RigidTransform& truth,
                                       const geometry::RigidTransform& estimate) {
  double sum = 0;
  for (const auto& m : layout.markers) sum += (truth.apply(m.centre) - estimate.apply(m.centre)).norm();
  return sum / static_cast<double>(layout.markers.size());
}

}  // namespace fabmark::registration::test
