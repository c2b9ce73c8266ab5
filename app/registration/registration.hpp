// SPDX-License-Identifier: MIT
// 6-DOF registration of one IR stereo frame: detect (both images), stereo match,
// identify by inter-marker distances, fit (Umeyama/Kabsch), refine by reprojection
// in both cameras. With a previous pose, the tracking fast path runs first:
//
//   predict   every layout marker facing the cameras is projected with the last
//             pose; first the detector's corner stage alone runs at each
//             prediction (the ring's image shape predicted too); if that
//             confirms too few, the whole detector runs in a window around each
//   match     each prediction takes the nearest detection within the gate, in
//             each image separately (no triangulation, no identification)
//   refine    reprojection refinement from the last pose; accepted when at least
//             `track_min_markers` markers are matched (three suffice: the paper's
//             method needs four for its unique distance match) and the RMS
//             reprojection error is under `track_max_rms_px`
//
// and any failure falls back to full identification on the whole frame.
// Everything is sized at construction; a frame allocates nothing after the first.
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/geometry/stereo.hpp"
#include "app/markers/detector.hpp"
#include "app/markers/layout.hpp"
#include "app/registration/identification.hpp"
#include "app/registration/motion_prior.hpp"
#include "app/registration/pose_refinement.hpp"
#include "app/registration/stereo_matching.hpp"

namespace fabmark::registration {

struct RegistrationConfig {
  markers::DetectorConfig detector;
  StereoConfig stereo;
  IdentificationConfig identification;
  double accept_rms_px = 1.5;  // a refined pose worse than this is not reported
  double inlier_px = 2.5;      // layout markers re-admitted after identification
  bool tracking = true;
  double track_gate_px = 12;  // prediction to detection, per image
  double track_window = 2.0;  // detection window side, in predicted ring diameters (+ gate)
  int track_min_markers = 3;
  double track_max_rms_px = 0.8;
  double track_inlier_px = 0.6;  // image points further from the refined pose are dropped
  // The pose's trust (pose_uncertainty): image noise at least the detector's centre
  // error (markers README: 0.036 px mean naive, 0.108 px covering-like, rendered at
  // 450-550 mm), and a 1-sigma displacement of the object's farthest point no more
  // than 1 mm: the paper's misregistration is 0.8-1.4 mm (section 4.2), so a pose
  // less certain than that would by itself use the whole budget.
  double trust_noise_px = 0.1;
  // Ambiguous identification, settled by what is not there: under each equally good
  // assignment, count the layout markers it predicts in both images (facing both
  // cameras within absent_view_angle_deg, the whole ring inside each image) that
  // have no detection near their projection in either. A marker that faces the
  // cameras this squarely is found (`fabmark eval detection`: 100 % up to 60
  // degrees), unless something hides it, so the true assignment has few; one that
  // has at least absent_margin fewer than every other is chosen, else the answer
  // stays ambiguous. 2, not 1: one marker hidden by the object itself (a bunny's
  // ear) must not make the choice. Off by default (a margin no count reaches):
  // placement's fast model (placement/fast_model.hpp) cannot model this
  // viewpoint-dependent choice, and with it on `fabmark place` would search for a
  // tracker other than the one that runs (its agreement with the faithful check
  // fell to 85 % on the cone). Set absent_margin = 2 to use it; `eval scenes`
  // measured 87.7 % against 86.7 % without.
  double absent_view_angle_deg = 60;
  int absent_margin = 1000;
  double max_displacement_sigma_mm = 1.0;
};

// uncertain: a pose was fitted, but the observations do not fix it well enough to
// project with (`PoseEstimate::uncertainty` says how badly: three markers nearly
// in a line leave the rotation about that line free). It is reported, never used:
// the tracking path does not continue from it and the appliance does not project it.
enum class PoseStatus { ok, ambiguous, not_found, uncertain };
const char* to_string(PoseStatus s) noexcept;

struct FrameTimings {  // milliseconds
  double detect = 0, stereo = 0, identify = 0, refine = 0, total = 0;
};

struct PoseEstimate {
  PoseStatus status = PoseStatus::not_found;
  geometry::RigidTransform pose;  // model -> IR-left (X_cam = R X_model + t)
  double reprojection_px = 0;     // mean Euclidean error in the IR-left image
  double rms_px = 0;              // RMS over both images
  bool tracked = false;           // came from the tracking fast path
  int detections_left = 0, detections_right = 0, stereo_points = 0;
  int identified_markers = 0;    // size of the winning distance assignment (full path)
  double identified_rms_px = 0;  // its reprojection RMS after the first refinement
  PoseUncertainty uncertainty;   // of `pose` (ok and uncertain only)
  FrameTimings timings;
};

class Registration {
 public:
  Registration(const geometry::StereoPair& pair, const markers::MarkerLayout& layout, const RegistrationConfig& config);

  // The next frame of a sequence (tracking if enabled, from the pose the last two
  // ok poses predict: motion_prior.hpp). `exposure_time`: when the pair was
  // exposed (ns, monotonic); without it, pairs are taken as equally spaced.
  const PoseEstimate& process(const cv::Mat& left, const cv::Mat& right, std::int64_t exposure_time = -1);
  // A single frame from scratch; forgets the last pose.
  const PoseEstimate& estimate(const cv::Mat& left, const cv::Mat& right);
  void reset() noexcept { motion_.missed(); }

  // Layout indices of the markers used by the last estimate.
  [[nodiscard]] std::span<const int> markers_used() const noexcept { return used_; }
  [[nodiscard]] const PoseEstimate& last() const noexcept { return estimate_; }

 private:
  bool track(const cv::Mat& left, const cv::Mat& right);
  bool track_corners(const cv::Mat& left, const cv::Mat& right);
  bool accept_track(const geometry::RigidTransform& from);
  // Sets the estimate from a refined pose on observations_: ok, or uncertain when
  // the observations do not fix it (see RegistrationConfig::max_displacement_sigma_mm).
  void conclude(const RefinedPose& r);
  [[nodiscard]] int absent_markers(std::span<const markers::MarkerDetection> left,
                                   std::span<const markers::MarkerDetection> right,
                                   const geometry::RigidTransform& pose, std::span<const int> assignment) const;
  // Chooses among the identifier's candidates (see absent_margin); false: no choice.
  bool choose_by_absent_markers(std::span<const markers::MarkerDetection> left,
                                std::span<const markers::MarkerDetection> right, geometry::RigidTransform& chosen);
  void full(const cv::Mat& left, const cv::Mat& right);
  void readmit(std::span<const markers::MarkerDetection> left, std::span<const markers::MarkerDetection> right,
               const geometry::RigidTransform& pose, double gate_px);

  geometry::StereoPair pair_;
  markers::MarkerLayout layout_;
  RegistrationConfig config_;
  markers::MarkerDetector left_detector_, right_detector_;
  StereoMatcher matcher_;
  MarkerIdentifier identifier_;
  std::vector<Eigen::Vector3d> measured_;
  std::vector<MarkerObservation> observations_;
  std::vector<int> observed_marker_;  // layout index per observation
  std::vector<int> used_;
  std::vector<cv::Rect> left_windows_, right_windows_;
  std::vector<Eigen::Vector2d> predicted_left_, predicted_right_;
  std::vector<double> predicted_diameter_;
  std::vector<char> taken_left_, taken_right_;
  std::vector<markers::MarkerDetector::CornerGuess> guesses_left_, guesses_right_;
  std::vector<markers::MarkerDetection> corners_left_, corners_right_;
  std::vector<char> found_left_, found_right_;
  std::vector<int> guess_marker_;
  PoseEstimate estimate_;
  PoseEstimate uncertain_;  // this frame's uncertain prediction, while full identification runs
  std::vector<int> uncertain_used_;
  bool has_uncertain_ = false;
  MotionPrior motion_;
  geometry::RigidTransform from_;  // this pair's predicted pose, tracking's start
  std::int64_t pairs_ = 0;         // the time of a pair given none
};

}  // namespace fabmark::registration
