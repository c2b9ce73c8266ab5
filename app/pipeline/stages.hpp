// SPDX-License-Identifier: MIT
// The seams of the real-time loop: what the appliance asks of registration
// (track) and of rendering + compensation (project). Each call happens on the
// loop's processing thread, gets preallocated buffers, and must not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "app/geometry/rigid_transform.hpp"
#include "hal/frame.hpp"
#include "hal/projector.hpp"
#include "platform/clock.hpp"

namespace fabmark::pipeline {

struct FramePair {
  hal::FrameView left;
  hal::FrameView right;
  std::uint32_t index = 0;  // pair counter
};

// uncertain: a pose the observations do not fix well enough to project with.
enum class TrackState : std::uint8_t { lost, tracking, ambiguous, held, uncertain };

// Plain numbers (trivially copyable) so it can pass through a Mailbox.
struct PoseSample {
  TrackState state = TrackState::lost;
  double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // model -> IR-left, row-major; valid unless lost
  double t[3] = {0, 0, 0};                    // mm
  MonoNs exposure_ns = 0;                     // when the frames it came from were exposed
  // The middle of the period the loop expects to show it for (0: not yet known):
  // the vblank it is shown from plus half a period. A projector holds a frame's
  // light for the whole period (sample and hold), so for a moving object the mean
  // misregistration over the period is least for the pose of its middle: at 0.25
  // m/s, 60 Hz, the object travels 4.2 mm while one frame is lit.
  MonoNs display_ns = 0;
  bool predicted = false;  // moved from exposure_ns to display_ns by the loop's predictor
  int markers = 0;         // markers used
  double reprojection_px = 0;

  [[nodiscard]] geometry::RigidTransform pose() const noexcept {
    geometry::RigidTransform p;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) p.R(i, j) = R[3 * i + j];
      p.t(i) = t[i];
    }
    return p;
  }
  void set_pose(const geometry::RigidTransform& p) noexcept {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R[3 * i + j] = p.R(i, j);
      t[i] = p.t(i);
    }
  }
};

// Several printed objects at once (beyond the paper's one): the most a loop tracks.
inline constexpr std::size_t kMaxObjects = 4;

// Every object's newest pose, in the layouts' order (fixed size: a Mailbox value).
struct ObjectPoses {
  std::uint32_t count = 0;
  std::array<PoseSample, kMaxObjects> pose;
};

class PoseStage {
 public:
  virtual ~PoseStage() = default;
  virtual PoseSample track(const FramePair& frames) = 0;
  // How many objects track_objects() answers for (1 to kMaxObjects).
  [[nodiscard]] virtual std::size_t objects() const noexcept { return 1; }
  // Every object's pose from one pair, into out[0, objects()).
  virtual void track_objects(const FramePair& frames, std::span<PoseSample> out) { out[0] = track(frames); }
};

class ProjectionStage {
 public:
  virtual ~ProjectionStage() = default;
  // Fills the projector's back buffer for this pose (or a neutral frame when the
  // pose is lost and the hold time passed).
  virtual void project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) = 0;
  // Several objects in one frame: each pose shown unless its state is neither
  // tracking nor held; `neutral` when none is. One object: project().
  virtual void project_objects(std::span<const PoseSample> poses, bool neutral, const hal::BackBuffer& out) {
    project(poses[0], neutral, out);
  }
  // A frame from the RGB camera, for the closed loop (its exposure_start_ns says
  // which projector frame it saw).
  virtual void observe(const hal::FrameView& rgb) = 0;
  // The frame from the last project() is on screen since this vblank.
  virtual void presented(MonoNs /*vblank_ns*/) {}
};

}  // namespace fabmark::pipeline
