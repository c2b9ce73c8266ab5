// SPDX-License-Identifier: MIT
// The steps one object's pose is made of once its markers are matched to
// detections, shared by the one-object tracker (registration.hpp) and the
// several-object one (objects_registration.hpp): re-admitting every layout marker
// a pose explains, keeping a tracked pose only on image points it explains, and
// deciding whether a pose is trusted. None allocates beyond the vectors' reserve.
#pragma once

#include <span>
#include <vector>

#include "app/geometry/stereo.hpp"
#include "app/markers/detector.hpp"
#include "app/markers/layout.hpp"
#include "app/registration/pose_refinement.hpp"

namespace fabmark::registration {

struct RegistrationConfig;
struct PoseEstimate;

// The nearest detection to `p` within `gate` px whose `taken` flag is 0; -1 if none.
int nearest_free(std::span<const markers::MarkerDetection> detections, std::span<const char> taken,
                 const Eigen::Vector2d& p, double gate) noexcept;

// Every layout marker facing IR-left under `pose` with a free detection within
// `gate_px` of its projection in either image becomes an observation (appended
// with its layout index); the detections it takes are flagged in `taken_*`.
void readmit_markers(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                     std::span<const markers::MarkerDetection> left, std::span<const markers::MarkerDetection> right,
                     const geometry::RigidTransform& pose, double gate_px, std::span<char> taken_left,
                     std::span<char> taken_right, std::vector<MarkerObservation>& observations,
                     std::vector<int>& observed_marker);

// A pose kept by tracking: refined from `from`, every image point more than
// config.track_inlier_px off it dropped (a prediction can lock onto a
// neighbour's edge or a marker behind an ear), refined again. False when fewer
// than config.track_min_markers remain seen by both cameras or the RMS is over
// config.track_max_rms_px; `observations` and `observed_marker` keep the inliers.
bool refine_tracked(const geometry::StereoPair& pair, const RegistrationConfig& config,
                    std::vector<MarkerObservation>& observations, std::vector<int>& observed_marker,
                    const geometry::RigidTransform& from, RefinedPose& out);

// Sets `out`'s pose, errors and trust from a refined pose on `observations`: ok,
// or uncertain when they do not fix it (RegistrationConfig::max_displacement_sigma_mm
// for the object's farthest marker from the observed ones).
void conclude_pose(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                   const RegistrationConfig& config, std::span<const MarkerObservation> observations,
                   const RefinedPose& r, PoseEstimate& out);

}  // namespace fabmark::registration
