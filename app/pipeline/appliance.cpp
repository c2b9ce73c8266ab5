// SPDX-License-Identifier: MIT
#include "app/pipeline/appliance.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <thread>

#include "platform/allocation_counter.hpp"

namespace fabmark::pipeline {
namespace {

void sleep_for_s(double seconds) {
  timespec ts{static_cast<time_t>(seconds),
              static_cast<long>((seconds - static_cast<double>(static_cast<time_t>(seconds))) * 1e9)};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

// "who: note", or nothing when the note is empty.
void copy_note(char (&dst)[176], const char* who, const RealtimeReport& r) {
  dst[0] = '\0';
  if (r.note[0] != '\0') std::snprintf(dst, sizeof dst, "%s: %s", who, r.note);
}

// The two threads' notes as one line ("" when neither has one).
void join_notes(char* out, std::size_t cap, const char* a, const char* b) {
  // A buffer too short for both cuts the line: a log line needs only its start.
  if (std::snprintf(out, cap, "%s%s%s", a, a[0] != '\0' && b[0] != '\0' ? " | " : "", b) < 0) out[0] = '\0';
}

// A long driver message is cut, not refused: the log line only needs its start.
void copy_truncated(char* dst, std::size_t cap, const char* src) {
  const std::size_t n = std::min(std::strlen(src), cap - 1);
  std::memcpy(dst, src, n);
  dst[n] = '\0';
}

}  // namespace

Appliance::Appliance(hal::Rig rig, PoseStage& tracker, ProjectionStage& projection, ApplianceConfig config)
    : rig_(rig), tracker_(tracker), projection_(projection), config_(config) {
  const std::size_t n = std::clamp<std::size_t>(tracker_.objects(), 1, kMaxObjects);
  predictors_.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    PosePredictorConfig c = config_.prediction;
    if (k > 0 && k - 1 < config_.object_centres.size()) c.centre_model = config_.object_centres[k - 1];
    predictors_.emplace_back(c);
  }
}

void Appliance::publish_loss(Mailbox<CameraFault>& faults, std::atomic<MonoNs>& back, const char* name,
                             const Status& why) {
  CameraFault fault;
  copy_truncated(fault.camera, sizeof fault.camera, name);
  copy_truncated(fault.message, sizeof fault.message, why.c_str());
  fault.at_ns = monotonic_now_ns();
  // Cleared before the fault is seen: a return read after it is this loss's.
  back.store(0, std::memory_order_release);
  faults.publish(fault);
}

void Appliance::recover_camera(hal::Camera& camera, const char* name, const Status& why,
                               const std::atomic<bool>& stop) {
  cameras_down_.store(true, std::memory_order_release);
  publish_loss(camera_faults_, back_ns_, name, why);
  double backoff = config_.retry_backoff_min_s;
  while (!stop.load(std::memory_order_acquire)) {
    (void)camera.stop();  // closing a lost device may fail; reopening is what counts
    if (camera.start().is_ok()) {
      recoveries_count_.fetch_add(1, std::memory_order_relaxed);
      cameras_down_.store(false, std::memory_order_release);
      return;
    }
    sleep_for_s(backoff);
    backoff = std::min(backoff * 2, config_.retry_backoff_max_s);
  }
}

void Appliance::capture_loop(const std::atomic<bool>& stop, const std::atomic<bool>& requested) {
  // The caller's stop request is seen here as well as by the processing loop, so
  // the two wind down side by side (a frame being read out here, the last vblank
  // there) instead of one after the other: SIGTERM to exit in 100 ms.
  const auto stopping = [&] {
    return stop.load(std::memory_order_acquire) || requested.load(std::memory_order_acquire);
  };
  if (config_.realtime) apply_realtime(config_.capture_rt, "capture", capture_rt_note_);
  hal::Camera& left = *rig_.ir_left;
  hal::Camera& right = *rig_.ir_right;
  const auto period = static_cast<MonoNs>(1e9 / config_.frame_rate_hz);
  const auto timeout = static_cast<MonoNs>(config_.camera_timeout_periods * static_cast<double>(period));
  if (Status s = left.start(); !s) recover_camera(left, "IR-left", s, stop);
  if (Status s = right.start(); !s) recover_camera(right, "IR-right", s, stop);
  // A camera wait is cut into slices so a stop request is seen within one slice
  // (the daemon must exit within 100 ms of SIGTERM); a slice that times out
  // before the frame's deadline is not a missed frame, the wait goes on.
  const MonoNs slice = std::min<MonoNs>(timeout, ms_to_ns(20));
  auto wait_frame = [&](hal::Camera& camera, MonoNs deadline) {
    while (true) {
      const MonoNs until = std::min(deadline, monotonic_now_ns() + slice);
      auto f = camera.wait(until);
      // A timeout before the slice ended is the camera's own verdict: pass it on.
      if (f || f.status().code() != ErrorCode::timeout || until >= deadline || monotonic_now_ns() < until || stopping())
        return f;
    }
  };
  std::uint32_t index = 0;
  std::int64_t last_left_seq = -1;
  auto release_done = [&] {
    while (auto d = done_.pop()) {
      left.release(d->left);
      right.release(d->right);
    }
  };
  while (!stopping()) {
    release_done();
    (void)rig_.ir->arm(config_.strobe);  // a refused pulse shows up as a dark frame, counted downstream
    const MonoNs deadline = monotonic_now_ns() + timeout;
    auto l = wait_frame(left, deadline);
    if (!l) {
      if (l.status().code() == ErrorCode::device_lost) {
        recover_camera(left, "IR-left", l.status(), stop);
      } else {
        missed_count_.fetch_add(1, std::memory_order_relaxed);
        // No free buffer: the processing side still holds them all. Spinning would
        // take the CPU it needs to catch up; the exposure is lost either way.
        if (l.status().code() == ErrorCode::busy) sleep_for_s(0.25 / config_.frame_rate_hz);
      }
      continue;
    }
    if (stopping()) {  // do not wait for the partner frame
      left.release(*l);
      break;
    }
    auto r = wait_frame(right, deadline);
    if (!r) {
      left.release(*l);
      if (r.status().code() == ErrorCode::device_lost)
        recover_camera(right, "IR-right", r.status(), stop);
      else
        missed_count_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (last_left_seq >= 0 && l->sequence > last_left_seq + 1) {
      missed_count_.fetch_add(l->sequence - static_cast<std::uint32_t>(last_left_seq) - 1, std::memory_order_relaxed);
    }
    last_left_seq = l->sequence;
    if (!captured_.push(FramePair{*l, *r, index++})) {
      // The processing side is four pairs behind: this pair cannot be queued.
      left.release(*l);
      right.release(*r);
      missed_count_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    captured_count_.fetch_add(1, std::memory_order_relaxed);
    if (back_ns_.load(std::memory_order_relaxed) == 0) back_ns_.store(monotonic_now_ns(), std::memory_order_release);
  }
  capture_running_.store(false, std::memory_order_release);
  // The processing thread returns what it holds before it exits; take it back.
  release_done();
  (void)left.stop();
  (void)right.stop();
}

Status Appliance::process_loop(const std::atomic<bool>& stop, std::uint64_t max_frames) {
  if (config_.realtime) apply_realtime(config_.process_rt, "process", process_rt_note_);
  const auto period = static_cast<MonoNs>(1e9 / config_.frame_rate_hz);
  const auto hold = static_cast<MonoNs>(config_.hold_pose_s * 1e9);
  // Per object: its pose this frame, the last one tracked and when.
  const std::size_t n = predictors_.size();
  std::array<PoseSample, kMaxObjects> poses{}, last_good{};
  std::array<bool, kMaxObjects> have_good{};
  std::array<MonoNs, kMaxObjects> last_good_at{};
  ObjectPoses published;
  published.count = static_cast<std::uint32_t>(n);
  MonoNs last_vblank = 0;
  std::uint64_t presented = 0;
  bool rgb_down = false;  // the RGB camera said device_lost and has given no frame since
  Status result = Status::ok();
  while (!stop.load(std::memory_order_acquire) && (max_frames == 0 || presented < max_frames)) {
    if (config_.allocation_window_frames > 0 && presented == config_.allocation_window_start)
      AllocationCounter::start();
    const MonoNs t0 = monotonic_now_ns();
    // Newest pair; older ones go straight back (drop-oldest).
    std::optional<FramePair> newest;
    while (auto p = captured_.pop()) {
      if (newest) {
        ++stats_.pairs_dropped;
        while (!done_.push(*newest)) std::this_thread::yield();
      }
      newest = p;
    }
    bool any_tracked = false;
    for (std::size_t k = 0; k < n; ++k) poses[k] = PoseSample{};
    if (newest) {
      tracker_.track_objects(*newest, std::span(poses.data(), n));
      const MonoNs t1 = monotonic_now_ns();
      stats_.track_ms.add(t1 - t0);
      if (live_ != nullptr) live_->offer_ir(newest->left, presented, t1);
      while (!done_.push(*newest)) std::this_thread::yield();
      for (std::size_t k = 0; k < n; ++k) {
        if (poses[k].state != TrackState::tracking) continue;
        last_good[k] = poses[k];
        have_good[k] = true;
        last_good_at[k] = t1;
        ++stats_.objects_tracked[k];
        any_tracked = true;
      }
      if (any_tracked) ++stats_.tracked;
    }
    const MonoNs now = monotonic_now_ns();
    // This frame is presented before the next vblank and shown from it: one period
    // after the last, or a whole number of periods later when this frame is late.
    MonoNs show_at = last_vblank != 0 ? last_vblank + period : now + period;
    while (show_at < now) show_at += period;
    bool neutral = true;
    for (std::size_t k = 0; k < n; ++k) {
      PoseSample& pose = poses[k];
      // Each object is held on its own: one lost does not blank the others.
      if (pose.state != TrackState::tracking && have_good[k] && now - last_good_at[k] <= hold) {
        pose = last_good[k];
        pose.state = TrackState::held;
      }
      const bool shown = pose.state == TrackState::tracking || pose.state == TrackState::held;
      neutral = neutral && !shown;
      published.pose[k] = pose;  // as measured (or held), before the prediction
      if (k == 0 && shown) poses_.publish(pose);
      if (newest && pose.state == TrackState::tracking) predictors_[k].update(pose);
      pose.display_ns = show_at + period / 2;  // lit from show_at for one period (stages.hpp)
      if (config_.predict && shown) pose = predictors_[k].predict(pose, pose.display_ns);
    }
    if (!neutral) object_poses_.publish(published);

    auto buffer = rig_.out->acquire();
    if (!buffer) {
      if (buffer.status().code() == ErrorCode::busy) {
        // A flip is still pending: let it complete and try next period.
        if (Status s = rig_.out->wait_vblank(now + 2 * period); s.code() == ErrorCode::device_lost) {
          result = s;
          break;
        }
        continue;
      }
      result = buffer.status();
      break;
    }
    const MonoNs t2 = monotonic_now_ns();
    projection_.project_objects(std::span<const PoseSample>(poses.data(), n), neutral, *buffer);
    const MonoNs t3 = monotonic_now_ns();
    stats_.project_ms.add(t3 - t2);
    if (live_ != nullptr) live_->offer_projector(*buffer, presented, t3);
    if (Status s = rig_.out->present(*buffer); !s) {
      if (s.code() == ErrorCode::device_lost) {
        result = s;
        break;
      }
      continue;
    }
    const MonoNs t4 = monotonic_now_ns();
    stats_.present_ms.add(t4 - t3);
    const MonoNs work = t4 - t0;
    stats_.work_ms.add(work);
    if (work > period) ++stats_.deadline_misses;
    if (neutral) ++stats_.neutral_frames;
    if (Status s = rig_.out->wait_vblank(monotonic_now_ns() + 3 * period); !s) {
      if (s.code() == ErrorCode::device_lost) {
        result = s;
        break;
      }
      ++stats_.deadline_misses;
    }
    const MonoNs vblank = rig_.out->last_vblank_ns();
    projection_.presented(vblank);
    if (last_vblank != 0) stats_.period_jitter_ms.add(std::abs(vblank - last_vblank - period));
    last_vblank = vblank;
    if (newest && any_tracked) stats_.latency_ms.add(vblank - newest->left.exposure_start_ns);
    ++presented;
    progress_.store(presented, std::memory_order_relaxed);
    MonoNs observe_ns = 0;
    if (rig_.rgb != nullptr) {
      // Whatever the RGB camera has delivered, without waiting for it: it may run
      // slower than the projector and late by frames; each frame's timestamps tell
      // the projection stage which projector frame it saw. Only the newest is
      // observed: a backlog (the loop fell behind, a camera delivering faster than
      // the stage learns) would otherwise take the next frames' time. A camera that
      // lost its device is reopened by its driver on a later call.
      std::optional<hal::FrameView> newest_rgb;
      while (true) {
        auto rgb = rig_.rgb->wait(monotonic_now_ns());
        if (!rgb) {
          // Told once per outage (each wait while it is lost says so again).
          if (rgb.status().code() == ErrorCode::device_lost && !rgb_down) {
            rgb_down = true;
            publish_loss(rgb_faults_, rgb_back_ns_, "RGB", rgb.status());
          }
          break;
        }
        if (rgb_down) {
          rgb_down = false;
          rgb_back_ns_.store(monotonic_now_ns(), std::memory_order_release);
        }
        stats_.rgb_latency_ms.add(monotonic_now_ns() - rgb->exposure_start_ns);
        ++stats_.rgb_frames;
        if (newest_rgb) {
          ++stats_.rgb_dropped;
          rig_.rgb->release(*newest_rgb);
        }
        newest_rgb = *rgb;
      }
      if (newest_rgb) {
        const MonoNs taken = monotonic_now_ns();
        projection_.observe(*newest_rgb);
        rig_.rgb->release(*newest_rgb);
        observe_ns = monotonic_now_ns() - taken;
      }
    }
    stats_.cycle_ms.add(work + observe_ns);
    if (config_.allocation_window_frames > 0 &&
        presented == config_.allocation_window_start + config_.allocation_window_frames) {
      stats_.steady_state_allocations = static_cast<std::int64_t>(AllocationCounter::stop());
      stats_.steady_state_frames = config_.allocation_window_frames;
    }
  }
  // A run stopped inside the window (a signal, a slow machine): the frames so far.
  const std::uint64_t window_end = config_.allocation_window_start + config_.allocation_window_frames;
  if (config_.allocation_window_frames > 0 && presented > config_.allocation_window_start && presented < window_end) {
    stats_.steady_state_allocations = static_cast<std::int64_t>(AllocationCounter::stop());
    stats_.steady_state_frames = presented - config_.allocation_window_start;
  }
  stats_.frames_presented = presented;
  return result;
}

void Appliance::apply_realtime(const RealtimeConfig& rt, const char* who, char (&note)[176]) noexcept {
  copy_note(note, who, make_current_thread_realtime(rt));
  realtime_applied_.fetch_add(1, std::memory_order_release);
}

bool Appliance::realtime_refusals(char* out, std::size_t cap) const noexcept {
  if (realtime_applied_.load(std::memory_order_acquire) < 2) return false;
  join_notes(out, cap, capture_rt_note_, process_rt_note_);
  return true;
}

Status Appliance::run(const std::atomic<bool>& stop, std::uint64_t max_frames) {
  if (!rig_.ir_left || !rig_.ir_right || !rig_.ir || !rig_.out) {
    return Status::error(ErrorCode::invalid_argument,
                         "appliance: the rig lacks an IR camera, the strobe or the projector");
  }
  // The RGB camera belongs to the processing thread, which alone touches it.
  if (rig_.rgb != nullptr) {
    if (Status s = rig_.rgb->start(); !s) return s.prefix("appliance: RGB camera: ");
  }
  std::atomic<bool> stop_capture{false};
  capture_running_.store(true);
  std::thread capture([this, &stop_capture, &stop] { capture_loop(stop_capture, stop); });
  Status s = process_loop(stop, max_frames);
  stop_capture.store(true, std::memory_order_release);
  capture.join();
  if (rig_.rgb != nullptr) (void)rig_.rgb->stop();
  stats_.pairs_captured = captured_count_.load();
  stats_.frames_missed = missed_count_.load();
  stats_.camera_recoveries = recoveries_count_.load();
  join_notes(stats_.realtime_note, sizeof stats_.realtime_note, capture_rt_note_, process_rt_note_);
  // Frames still queued were captured and never processed: give the slots back.
  while (auto p = captured_.pop()) {
    rig_.ir_left->release(p->left);
    rig_.ir_right->release(p->right);
  }
  while (auto d = done_.pop()) {
    rig_.ir_left->release(d->left);
    rig_.ir_right->release(d->right);
  }
  return s;
}

}  // namespace fabmark::pipeline
