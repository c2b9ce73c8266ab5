// SPDX-License-Identifier: MIT
// The appliance's real-time loop over a hal::Rig. Two threads, no locks:
//   capture:  arm the strobe, wait for the IR pair (deadline), push the pair into a
//             ring; frames the processing side is done with come back through a
//             second ring and are released here, so each camera is only ever
//             touched by one thread.
//   process:  take the newest pair (drop-oldest when late), track, publish the pose
//             (latest-value mailbox), render + compensate into a back buffer,
//             present, wait for the vblank; hand the stage any RGB frame the
//             camera has delivered (never waiting for one).
// Faults: a late or missing frame is skipped and counted; a lost camera is
// reopened with exponential back-off while the last pose is held for
// `hold_pose_s`, then a neutral frame is shown; a lost projector ends run() with
// ErrorCode::device_lost (the supervisor restarts us); a stop request finishes the
// current frame and returns ok.
#pragma once

#include <atomic>
#include <cstdint>

#include "app/pipeline/live_view.hpp"
#include "app/pipeline/pose_predictor.hpp"
#include "app/pipeline/stages.hpp"
#include "hal/rig.hpp"
#include "platform/mailbox.hpp"
#include "platform/period_stats.hpp"
#include "platform/realtime.hpp"
#include "platform/spsc_ring.hpp"
#include "platform/status.hpp"

namespace fabmark::pipeline {

struct ApplianceConfig {
  double frame_rate_hz = 60;
  double hold_pose_s = 0.5;  // keep projecting the last pose this long after losing it
  double camera_timeout_periods = 3;
  double retry_backoff_min_s = 0.01;
  double retry_backoff_max_s = 1.0;
  hal::StrobePulse strobe{2'000'000, 0};
  RealtimeConfig capture_rt{60, -1, true, 256 * 1024};
  RealtimeConfig process_rt{55, -1, true, 256 * 1024};
  bool realtime = true;  // try SCHED_FIFO etc. (reported once when refused)
  // Project each tracked pose predicted to the vblank that shows it (pose_predictor.hpp)
  // instead of the pose at the IR exposure.
  bool predict = true;
  PosePredictorConfig prediction;
  // With several objects (PoseStage::objects() > 1): the centre each further
  // object turns about (model frame, its layout's centroid), objects 1, 2, ...;
  // one not given takes prediction.centre_model.
  std::vector<Eigen::Vector3d> object_centres;
  // Steady-state allocation window: count heap allocations (whole process) from
  // frame `allocation_window_start` for `allocation_window_frames` frames (0 = off).
  // Needs fabmark_allocation_counter linked into the executable.
  std::uint64_t allocation_window_start = 0;
  std::uint64_t allocation_window_frames = 0;
};

struct ApplianceStats {
  std::uint64_t pairs_captured = 0;
  std::uint64_t frames_missed = 0;  // timeouts and sequence gaps
  std::uint64_t pairs_dropped = 0;  // overtaken by a newer pair (drop-oldest)
  std::uint64_t camera_recoveries = 0;
  std::uint64_t frames_presented = 0;
  std::uint64_t neutral_frames = 0;
  std::uint64_t deadline_misses = 0;                         // processing longer than one period
  std::uint64_t tracked = 0;                                 // frames with any object tracked
  std::array<std::uint64_t, kMaxObjects> objects_tracked{};  // per object
  DurationHistogram track_ms;
  DurationHistogram project_ms;
  DurationHistogram present_ms;  // the frame handed to the driver (queued for the flip)
  DurationHistogram work_ms;     // track + project + present: the appliance's own work
  // The processor's whole time for a frame: work_ms and the RGB frames taken after
  // its vblank (the closed loop's learning); what a core must fit in a period.
  DurationHistogram cycle_ms;
  DurationHistogram period_jitter_ms;  // |vblank interval - nominal period|
  DurationHistogram latency_ms;        // exposure start -> vblank that showed it
  DurationHistogram rgb_latency_ms;    // RGB exposure start -> the loop took the frame
  std::uint64_t rgb_frames = 0;
  std::uint64_t rgb_dropped = 0;               // overtaken by a newer RGB frame before the stage saw them
  std::int64_t steady_state_allocations = -1;  // -1: not measured
  std::uint64_t steady_state_frames = 0;       // the frames they were counted over
  char realtime_note[360] = {};                // both threads' notes
};

// The last camera the capture thread found lost, and why: for the supervisor's log
// (the loop itself only counts). A fixed-size value, so the mailbox stays lock-free.
struct CameraFault {
  char camera[16] = {};    // "IR-left", "IR-right", "RGB"
  char message[200] = {};  // the driver's Status text
  MonoNs at_ns = 0;        // CLOCK_MONOTONIC
};

class Appliance {
 public:
  Appliance(hal::Rig rig, PoseStage& tracker, ProjectionStage& projection, ApplianceConfig config);

  // Thumbnails of the IR-left view and the projector frame for a control page, a
  // few times a second (null: none). Before run(); `view` outlives it.
  void set_live_view(LiveView* view) noexcept { live_ = view; }

  // Runs until `stop` is set, `max_frames` frames were presented (0 = no limit),
  // or the projector is lost. Safe to call once.
  Status run(const std::atomic<bool>& stop, std::uint64_t max_frames = 0);

  // The newest pose (the first object's), from any thread.
  [[nodiscard]] bool latest_pose(PoseSample& out) const noexcept { return poses_.read(out); }
  // Every object's, from any thread.
  [[nodiscard]] bool latest_poses(ObjectPoses& out) const noexcept { return object_poses_.read(out); }
  // Frames presented so far, from any thread: the loop's progress (the daemon's
  // watchdog is fed only while this grows).
  [[nodiscard]] std::uint64_t progress() const noexcept { return progress_.load(std::memory_order_relaxed); }
  // IR pairs captured so far and cameras restarted after a loss, from any thread:
  // a supervisor tells "no IR frames" from "frames without the object" by them.
  [[nodiscard]] std::uint64_t pairs_captured() const noexcept {
    return captured_count_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t camera_recoveries() const noexcept {
    return recoveries_count_.load(std::memory_order_relaxed);
  }
  // From any thread, once both loop threads have applied config.realtime (false
  // before, or with it off): what the system refused of it ("" when all was
  // granted), for the supervisor's log. stats().realtime_note holds the same
  // after run().
  bool realtime_refusals(char* out, std::size_t cap) const noexcept;
  // When the first pair after the newest camera loss was captured (0: none yet).
  [[nodiscard]] MonoNs back_after_loss_ns() const noexcept { return back_ns_.load(std::memory_order_acquire); }
  // The newest IR camera loss; `version` grows with each (see Mailbox::read).
  bool latest_camera_fault(CameraFault& out, std::uint64_t* version = nullptr) const noexcept {
    return camera_faults_.read(out, version);
  }
  // The RGB camera's, which its driver reopens itself (the loop never waits for
  // it): the newest loss, and when its first frame after that loss came (0: none yet).
  bool latest_rgb_fault(CameraFault& out, std::uint64_t* version = nullptr) const noexcept {
    return rgb_faults_.read(out, version);
  }
  [[nodiscard]] MonoNs rgb_back_after_loss_ns() const noexcept { return rgb_back_ns_.load(std::memory_order_acquire); }
  // Counters are only consistent after run() returned, or approximate during it.
  [[nodiscard]] const ApplianceStats& stats() const noexcept { return stats_; }

 private:
  // Until `stop` (the processing loop ended) or `requested` (the caller's stop).
  void capture_loop(const std::atomic<bool>& stop, const std::atomic<bool>& requested);
  Status process_loop(const std::atomic<bool>& stop, std::uint64_t max_frames);
  // Each loop thread's real-time set-up, into its own note, then published.
  void apply_realtime(const RealtimeConfig& rt, const char* who, char (&note)[176]) noexcept;
  void recover_camera(hal::Camera& camera, const char* name, const Status& why, const std::atomic<bool>& stop);
  static void publish_loss(Mailbox<CameraFault>& faults, std::atomic<MonoNs>& back, const char* name,
                           const Status& why);

  hal::Rig rig_;
  PoseStage& tracker_;
  ProjectionStage& projection_;
  ApplianceConfig config_;
  std::vector<PosePredictor> predictors_;  // one per object; the process thread's only
  LiveView* live_ = nullptr;
  SpscRing<FramePair, 4> captured_;
  SpscRing<FramePair, 16> done_;
  Mailbox<PoseSample> poses_;
  Mailbox<ObjectPoses> object_poses_;
  Mailbox<CameraFault> camera_faults_;
  Mailbox<CameraFault> rgb_faults_;
  ApplianceStats stats_;
  std::atomic<bool> capture_running_{false};
  std::atomic<std::uint64_t> captured_count_{0};
  std::atomic<std::uint64_t> missed_count_{0};
  std::atomic<std::uint64_t> recoveries_count_{0};
  // Written by each loop thread once, before it counts itself in realtime_applied_.
  char capture_rt_note_[176] = {}, process_rt_note_[176] = {};
  std::atomic<int> realtime_applied_{0};
  std::atomic<bool> cameras_down_{false};
  std::atomic<MonoNs> back_ns_{0};
  std::atomic<MonoNs> rgb_back_ns_{0};
  std::atomic<std::uint64_t> progress_{0};
};

}  // namespace fabmark::pipeline
