// SPDX-License-Identifier: MIT
#include "app/sim/sim_rgb_camera.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "platform/allocation_counter.hpp"
#include "platform/realtime.hpp"

namespace fabmark::sim {
namespace {
// The printed object's base colour (white filament, slightly warm): A = albedo x base.
const Eigen::Vector3f kBaseColour(0.95f, 0.93f, 0.90f);
constexpr int kSlots = 3;  // one held by the loop, one ready, one being rendered

MonoNs seconds_to_ns(double s) { return static_cast<MonoNs>(s * 1e9); }
}  // namespace

Result<std::unique_ptr<SimRgbCamera>> SimRgbCamera::create(const rig::VirtualWorld& rig,
                                                           const render::SceneObject& object,
                                                           const Trajectory& trajectory, const SimTiming& timing,
                                                           const SimProjector& projector, std::uint64_t seed,
                                                           const RgbCameraTiming& camera_timing) {
  if (!(camera_timing.frame_interval_s > 0) || !(camera_timing.exposure_s > 0) ||
      !(camera_timing.exposure_s <= camera_timing.frame_interval_s) || !(camera_timing.phase_s >= 0) ||
      !(camera_timing.latency_s >= 0))
    return Status::error(ErrorCode::invalid_argument,
                         "sim rgb camera: frame interval %g s, exposure %g s (at most the interval), phase %g s and "
                         "latency %g s must be positive",
                         camera_timing.frame_interval_s, camera_timing.exposure_s, camera_timing.phase_s,
                         camera_timing.latency_s);
  auto capture = RgbCapture::create(rig, seed);
  if (!capture) return capture.status();
  return std::unique_ptr<SimRgbCamera>(
      new SimRgbCamera(rig, object, trajectory, timing, projector, std::move(*capture), camera_timing));
}

SimRgbCamera::SimRgbCamera(const rig::VirtualWorld& rig, const render::SceneObject& object,
                           const Trajectory& trajectory, const SimTiming& timing, const SimProjector& projector,
                           RgbCapture capture, const RgbCameraTiming& camera_timing)
    : world_(rig, object),
      trajectory_(trajectory),
      timing_(timing),
      projector_(projector),
      capture_(std::move(capture)),
      camera_timing_(camera_timing),
      mode_{rig.rgb.width, rig.rgb.height, hal::PixelFormat::rgb24, camera_timing.frame_interval_s},
      second_rgb_(rig.projector.height, rig.projector.width, CV_8UC3),
      projector_rgb_(rig.projector.height, rig.projector.width, CV_8UC3),
      slots_(kSlots) {
  for (cv::Mat& s : shown_) s.create(rig.projector.height, rig.projector.width, CV_8UC4);
  for (Slot& slot : slots_) slot.image.create(rig.rgb.height, rig.rgb.width, CV_8UC3);
}

SimRgbCamera::~SimRgbCamera() { (void)stop(); }

MonoNs SimRgbCamera::exposure_start(std::uint64_t n) const noexcept {
  return timing_.start_ns + seconds_to_ns(camera_timing_.phase_s) +
         static_cast<MonoNs>(static_cast<double>(n) * camera_timing_.frame_interval_s * 1e9);
}

Status SimRgbCamera::start() {
  if (streaming_) return Status::ok();
  // The first exposure that starts from now on (virtual time: from the last vblank).
  const MonoNs now = timing_.real_time ? monotonic_now_ns() : std::max(projector_.last_vblank_ns(), timing_.start_ns);
  next_exposure_ = 0;
  while (exposure_start(next_exposure_) < now) ++next_exposure_;
  {
    const std::lock_guard lock(mutex_);
    for (Slot& slot : slots_) slot.state = SlotState::free;
    quit_ = false;
  }
  streaming_ = true;
  if (timing_.real_time) thread_ = std::thread([this] { run_thread(); });
  return Status::ok();
}

Status SimRgbCamera::stop() {
  {
    const std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  streaming_ = false;
  return Status::ok();
}

bool SimRgbCamera::render_exposure(std::uint64_t n, cv::Mat& out) {
  // The rendering stands in for the sensor; its allocations are not the appliance's.
  const AllocationCounter::Exempt simulator;
  const MonoNs t0 = exposure_start(n);
  const MonoNs length = seconds_to_ns(camera_timing_.exposure_s);
  const MonoNs t1 = t0 + length;
  MonoNs shown = 0, next_flip = 0;
  if (!projector_.frame_at(t0, shown_[0], shown, next_flip)) return false;
  float first = 1.f;
  const bool straddles = next_flip != 0 && next_flip < t1;
  if (straddles) {
    // A flip during the exposure: the sensor integrates both frames' light.
    MonoNs shown1 = 0, next1 = 0;
    if (!projector_.frame_at(t1 - 1, shown_[1], shown1, next1)) return false;
    first = static_cast<float>(static_cast<double>(next_flip - t0) / static_cast<double>(length));
    cv::cvtColor(shown_[1], second_rgb_, cv::COLOR_BGRA2RGB);
  }
  const auto at = [this](MonoNs t) { return trajectory_.at(static_cast<double>(t - timing_.start_ns) * 1e-9); };
  world_.set_pose(at(t0 + length / 2));
  world_.set_time(static_cast<double>(t0 + length / 2 - timing_.start_ns) * 1e-9);
  // The object moves while the sensor integrates: the image carries the motion
  // from the exposure's start to its end (16.7 ms at 60 Hz: millimetres at a hand's speed).
  MotionBlur* motion = world_.rgb_motion(at(t0), at(t1), static_cast<double>(t0 - timing_.start_ns) * 1e-9,
                                         static_cast<double>(t1 - timing_.start_ns) * 1e-9);
  cv::cvtColor(shown_[0], projector_rgb_, cv::COLOR_BGRA2RGB);  // XRGB8888 in memory is B, G, R, X
  RgbCaptureStats stats;
  if (!capture_
           .capture(world_.surface(CameraId::rgb), kBaseColour, projector_rgb_, straddles ? second_rgb_ : cv::Mat(),
                    first, out, stats, motion)
           .is_ok())
    return false;
  clipped_.store(stats.clipped_pixels, std::memory_order_relaxed);
  return true;
}

void SimRgbCamera::run_thread() {
  // The camera is hardware on a real rig; here its rendering needs a CPU. Between
  // the appliance's capture (60) and processing (55) threads, so SCHED_FIFO
  // threads of the appliance do not starve it (refused without privileges, like
  // theirs, and then all share the normal scheduler).
  // It idles at least as long as each render took, so it never holds a core for
  // more than half the time: the appliance's processing thread (below it) always
  // progresses; exposures that come while it idles are skipped, as a sensor's
  // frames are lost when nobody reads them out.
  (void)make_current_thread_realtime(RealtimeConfig{58, -1, false, 0});
  const MonoNs length = seconds_to_ns(camera_timing_.exposure_s);
  MonoNs idle_until = 0;
  std::unique_lock lock(mutex_);
  while (!quit_) {
    const MonoNs ended = exposure_start(next_exposure_) + length;
    const MonoNs now = monotonic_now_ns();
    if (now < std::max(ended, idle_until)) {
      wake_.wait_for(lock, std::chrono::nanoseconds(std::max(ended, idle_until) - now));
      continue;
    }
    // Fell behind (a render slower than the rate): exposures never read out are lost.
    while (exposure_start(next_exposure_ + 1) + length <= now) {
      ++next_exposure_;
      skipped_.fetch_add(1, std::memory_order_relaxed);
    }
    const auto free =
        std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.state == SlotState::free; });
    const std::uint64_t n = next_exposure_++;
    if (free == slots_.end()) {  // every buffer is queued or held: the frame is dropped
      skipped_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    free->state = SlotState::held;  // ours while we render into it
    lock.unlock();
    const MonoNs render_start = monotonic_now_ns();
    const bool ok = render_exposure(n, free->image);
    const MonoNs render_end = monotonic_now_ns();
    idle_until = render_end + (render_end - render_start);
    lock.lock();
    if (!ok) {
      free->state = SlotState::free;
      skipped_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    free->state = SlotState::ready;
    free->exposure_start_ns = exposure_start(n);
    free->deliver_ns = exposure_start(n) + length + seconds_to_ns(camera_timing_.latency_s);
    free->sequence = sequence_++;
  }
}

Result<hal::FrameView> SimRgbCamera::hand_out(Slot& slot, std::size_t index) {
  slot.state = SlotState::held;
  delivered_.fetch_add(1, std::memory_order_relaxed);
  hal::FrameView f;
  f.pixels = std::span<const std::byte>(reinterpret_cast<const std::byte*>(slot.image.data),
                                        slot.image.step[0] * static_cast<std::size_t>(slot.image.rows));
  f.width = slot.image.cols;
  f.height = slot.image.rows;
  f.stride = static_cast<int>(slot.image.step[0]);
  f.format = hal::PixelFormat::rgb24;
  f.exposure_start_ns = slot.exposure_start_ns;
  f.exposure_ns = seconds_to_ns(camera_timing_.exposure_s);
  f.sequence = slot.sequence;
  f.slot = static_cast<int>(index);
  return f;
}

Result<hal::FrameView> SimRgbCamera::wait(MonoNs deadline_ns) {
  if (!streaming_) return Status::error(ErrorCode::invalid_argument, "sim rgb camera: wait() before start()");
  if (!timing_.real_time) {
    // Virtual time: the last vblank is "now"; the next exposure is delivered once
    // its readout is done by then, rendered here.
    const MonoNs now = projector_.last_vblank_ns();
    const MonoNs length = seconds_to_ns(camera_timing_.exposure_s);
    const MonoNs latency = seconds_to_ns(camera_timing_.latency_s);
    if (exposure_start(next_exposure_) + length + latency > now)
      return Status::error(ErrorCode::timeout, "sim rgb camera: no frame before the deadline");
    const std::lock_guard lock(mutex_);
    const auto free =
        std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.state == SlotState::free; });
    if (free == slots_.end()) return Status::error(ErrorCode::busy, "sim rgb camera: every frame is held");
    const std::uint64_t n = next_exposure_++;
    if (!render_exposure(n, free->image))
      return Status::error(ErrorCode::timeout, "sim rgb camera: exposure %llu saw no known projector frame",
                           static_cast<unsigned long long>(n));
    free->exposure_start_ns = exposure_start(n);
    free->sequence = sequence_++;
    return hand_out(*free, static_cast<std::size_t>(free - slots_.begin()));
  }
  std::unique_lock lock(mutex_);
  while (true) {
    const MonoNs now = monotonic_now_ns();
    Slot* best = nullptr;
    for (Slot& s : slots_)
      if (s.state == SlotState::ready && s.deliver_ns <= now && (best == nullptr || s.deliver_ns < best->deliver_ns))
        best = &s;
    if (best != nullptr) return hand_out(*best, static_cast<std::size_t>(best - slots_.data()));
    if (now >= deadline_ns) return Status::error(ErrorCode::timeout, "sim rgb camera: no frame before the deadline");
    wake_.wait_for(lock, std::chrono::nanoseconds(std::min<MonoNs>(deadline_ns - now, 2'000'000)));
  }
}

void SimRgbCamera::release(const hal::FrameView& frame) {
  const std::lock_guard lock(mutex_);
  if (frame.slot >= 0 && frame.slot < static_cast<int>(slots_.size()))
    slots_[static_cast<std::size_t>(frame.slot)].state = SlotState::free;
}

}  // namespace fabmark::sim
