// SPDX-License-Identifier: MIT
// Several printed objects at once, each with its own layout (beyond the paper,
// whose section 5 names one object as a limit). One IR stereo frame is detected
// once for all of them; the detections are then handed out:
//
//   track     every object with a pose from the last frame predicts its markers
//             facing the cameras; each prediction takes a detection within the
//             gate, the nearest pairs first over all objects at once, so two
//             objects side by side cannot both take one ring. The pose is kept as
//             by the one-object tracker (pose_steps.hpp: three markers in both
//             images, inliers within 0.6 px); its detections are then taken.
//             While every object tracks, only windows around the predictions are
//             detected in; if one fails, the whole frame is detected and handed
//             out again.
//   identify  the detections nobody took are stereo-matched once; every object
//             not yet found runs its distance identification on those points.
//             A clique is accepted only if it is larger than every other object's
//             clique (identified or ambiguous) that shares a point with it: a
//             point set two layouts explain equally well is nobody's. The winner
//             is refined, re-admits free detections, takes them, and the rest
//             identify again on what is left.
//
// A detection serves one object at most; an object's answer is a PoseEstimate as
// Registration gives it (ok, ambiguous, not_found, uncertain). Everything is
// sized at construction; the tracking path allocates nothing after the first
// frame (the full detector's OpenCV contours aside, as in Registration).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/registration/registration.hpp"

namespace fabmark::registration {

class ObjectsRegistration {
 public:
  ObjectsRegistration(const geometry::StereoPair& pair, std::span<const markers::MarkerLayout> layouts,
                      const RegistrationConfig& config = {});

  // The next frame of a sequence: every object's estimate, in the layouts' order.
  // Each tracked object is looked for where its last two poses predict it
  // (motion_prior.hpp); `exposure_time` as Registration::process.
  std::span<const PoseEstimate> process(const cv::Mat& left, const cv::Mat& right, std::int64_t exposure_time = -1);
  // Forgets every last pose: the next frame is searched from scratch.
  void reset() noexcept;

  [[nodiscard]] std::size_t size() const noexcept { return objects_.size(); }
  [[nodiscard]] const PoseEstimate& estimate(std::size_t object) const noexcept { return objects_[object].estimate; }
  // What object's last estimate rests on: each observation's layout marker and
  // the detections' pixels (ok and uncertain poses; empty otherwise).
  [[nodiscard]] std::span<const int> markers_used(std::size_t object) const noexcept {
    return objects_[object].observed_marker;
  }
  [[nodiscard]] std::span<const MarkerObservation> observations(std::size_t object) const noexcept {
    return objects_[object].observations;
  }
  // Whether object's last answer is ambiguous because another object's clique
  // shares its points and is as large (its own layout identified it uniquely).
  [[nodiscard]] bool rivalled(std::size_t object) const noexcept { return objects_[object].rivalled; }
  // The frame's shared work (detection once, stereo once) and the sum of the
  // objects' identification and refinement, ms.
  [[nodiscard]] const FrameTimings& timings() const noexcept { return timings_; }
  // Whether the last frame was detected in windows only (every object tracked).
  [[nodiscard]] bool windowed() const noexcept { return windowed_; }

 private:
  struct Object {
    Object(const markers::MarkerLayout& layout, const IdentificationConfig& config);
    markers::MarkerLayout layout;
    MarkerIdentifier identifier;
    MotionPrior motion;
    geometry::RigidTransform from;  // this frame's predicted pose (has_last)
    bool has_last = false;          // tracked in an earlier frame: looked for at `from`
    bool done = false;              // this frame's answer is final
    bool rivalled = false;
    PoseEstimate estimate;
    std::vector<MarkerObservation> observations;
    std::vector<int> observed_marker;
    std::vector<Eigen::Vector2d> predicted_left, predicted_right;
    std::vector<double> predicted_diameter;    // px in IR-left
    std::vector<char> predicted;               // per layout marker: facing and inside both images
    std::vector<int> match_left, match_right;  // per layout marker: the detection given to it, -1 none
    // This frame's identification: its size and the stereo points it uses.
    IdentificationStatus id_status = IdentificationStatus::not_found;
    int id_size = 0;
    double id_rms = 0;
    geometry::RigidTransform id_pose;
    std::uint64_t id_points = 0;
  };
  struct Proposal {
    double distance;
    int object, marker, detection;
  };

  void begin_frame();
  bool detect_windows(const cv::Mat& left, const cv::Mat& right);
  void detect_all(const cv::Mat& left, const cv::Mat& right);
  void predict(Object& o) const;
  // Hands the detections of one image to the predictions, nearest first.
  void assign(std::span<const markers::MarkerDetection> detections, bool left_image);
  // The tracking step over every object with a last pose; false if one failed.
  bool track_all();
  void identify_rest();
  void identify_on_free_points();
  bool refine_identified(Object& o);
  void take_identified();  // the last refine_identified()'s re-admitted detections

  geometry::StereoPair pair_;
  RegistrationConfig config_;
  markers::MarkerDetector left_detector_, right_detector_;
  StereoMatcher matcher_;
  std::vector<Object> objects_;
  std::vector<PoseEstimate> estimates_;
  std::vector<markers::MarkerDetection> left_,
      right_;                                       // this frame's detections (copied: the detector's span is reused)
  std::vector<char> taken_left_, taken_right_;      // by an object this frame
  std::vector<char> scratch_left_, scratch_right_;  // an identified object's re-admission, before it is taken
  std::vector<char> assigned_;                      // assign(): given to a prediction
  std::vector<cv::Rect> left_windows_, right_windows_;
  std::vector<Proposal> proposals_;
  // Stereo points of the untaken detections, and the subset still free.
  std::vector<markers::MarkerDetection> free_left_, free_right_;
  std::vector<int> free_left_index_, free_right_index_;  // into left_ / right_
  std::vector<StereoMarker> points_;
  std::vector<Eigen::Vector3d> measured_;
  std::vector<int> measured_point_;  // measured_ index -> points_ index
  std::vector<char> point_taken_;
  FrameTimings timings_;
  bool windowed_ = false;
  std::int64_t pairs_ = 0;  // the time of a pair given none
};

}  // namespace fabmark::registration
