// SPDX-License-Identifier: MIT
// Pose refinement: the rigid fit of 3-D points (paper section 3.3, [34], [35])
// weighs every triangulated point alike, though depth is measured several times
// worse than the image directions. Minimising the reprojection error of the model
// markers in both IR images instead uses each camera where it is accurate:
//
//   min over (R, t)  sum_i |pi_L(R X_i + t) - x_i^L|^2 + |pi_R(R_RL (R X_i + t) + t_RL) - x_i^R|^2
//
// by Levenberg-Marquardt on the 6 parameters of a left-multiplied update
// (R, t) <- (exp([w]x) R, exp([w]x) t + tau), with distortion in the Jacobian.
// A marker seen by one camera only contributes its one residual, so the tracking
// path keeps a pose with three markers even when some are lost in one image.
// Fixed-size Eigen throughout: no allocation.
#pragma once

#include <Eigen/Core>
#include <span>

#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"

namespace fabmark::registration {

struct MarkerObservation {
  Eigen::Vector3d model = Eigen::Vector3d::Zero();  // marker centre, model frame, mm
  Eigen::Vector2d px_left = Eigen::Vector2d::Zero();
  Eigen::Vector2d px_right = Eigen::Vector2d::Zero();
  bool has_left = false, has_right = false;
};

struct RefinedPose {
  geometry::RigidTransform pose;
  double rms_px = 0;        // over every residual of both images
  double left_mean_px = 0;  // mean Euclidean error in the IR-left image (paper section 4.2)
  int iterations = 0;
  bool converged = false;
};

RefinedPose refine_pose(const geometry::StereoPair& pair, std::span<const MarkerObservation> observations,
                        const geometry::RigidTransform& initial, int max_iterations = 12);

// How well the observations fix a pose. The Gauss-Newton normal matrix H of the
// reprojection error at the pose gives Cov(w, tau) = sigma^2 H^-1 for an image
// noise of sigma px per coordinate (the first-order covariance of a least-squares
// estimate, Hartley & Zisserman 2003, section 5.2). It is re-expressed for a
// rotation about the observed markers' centroid, so that a rotation about the
// camera is not read as a translation of the object. Three markers in a line
// leave the rotation about that line free: H is singular there, or nearly so.
struct PoseUncertainty {
  double rotation_deg = 0;     // 1 sigma about the least constrained axis
  double translation_mm = 0;   // 1 sigma of the markers' centroid, least constrained direction
  double displacement_mm = 0;  // bound on the 1-sigma move of a point radius_mm from the centroid
  double noise_px = 0;         // sigma used: the residuals' estimate, at least min_noise_px
  bool degenerate = false;     // a direction the observations do not constrain at all (the sigmas are infinite)
};

// `radius_mm`: how far from the observed markers' centroid the object reaches
// (where a rotation error moves the projection most).
PoseUncertainty pose_uncertainty(const geometry::StereoPair& pair, std::span<const MarkerObservation> observations,
                                 const geometry::RigidTransform& pose, double min_noise_px, double radius_mm);

// The centroid of the observations' model points (model frame).
Eigen::Vector3d observed_centroid(std::span<const MarkerObservation> observations);

// Reprojection of a pose without refining it.
RefinedPose evaluate_pose(const geometry::StereoPair& pair, std::span<const MarkerObservation> observations,
                          const geometry::RigidTransform& pose);

}  // namespace fabmark::registration
