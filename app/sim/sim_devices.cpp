// SPDX-License-Identifier: MIT
#include "app/sim/sim_devices.hpp"

#include <algorithm>
#include <cerrno>
#include <ctime>

#include "platform/allocation_counter.hpp"

namespace fabmark::sim {
namespace {

// Sleeps until an absolute CLOCK_MONOTONIC time (restarting after signals).
void sleep_until(MonoNs t) {
  timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

Status SimStrobe::arm(const hal::StrobePulse& pulse) {
  if (pulse.width_ns <= 0) return Status::error(ErrorCode::invalid_argument, "sim strobe: pulse width must be > 0 ns");
  pending_.store(true, std::memory_order_release);
  last_pulse_ns_ = monotonic_now_ns() + pulse.delay_ns;
  return Status::ok();
}

Status SimStrobe::fire(const hal::StrobePulse& pulse) {
  if (pulse.width_ns <= 0) return Status::error(ErrorCode::invalid_argument, "sim strobe: pulse width must be > 0 ns");
  last_pulse_ns_ = monotonic_now_ns();
  return Status::ok();
}

SimCamera::SimCamera(VirtualRig& world, CameraId id, const Trajectory& trajectory, const SimTiming& timing,
                     SimStrobe& strobe, std::uint64_t seed, std::atomic<std::uint32_t>* exposure_counter,
                     const std::atomic<std::uint32_t>* follow, int slots)
    : world_(world),
      id_(id),
      trajectory_(trajectory),
      timing_(timing),
      strobe_(strobe),
      seed_(seed),
      exposure_counter_(exposure_counter),
      follow_(follow) {
  const geometry::PinholeCamera& cam = id == CameraId::ir_left    ? world.rig().ir.left
                                       : id == CameraId::ir_right ? world.rig().ir.right
                                                                  : world.rig().rgb;
  const bool ten_bit = world.rig().ir_sensor.bits == 10;
  mode_ = {cam.width, cam.height, ten_bit ? hal::PixelFormat::y10 : hal::PixelFormat::grey, timing.frame_interval_s};
  slots_ = FrameSlots(std::max(slots, 2), cam.height, cam.width, ten_bit ? CV_16UC1 : CV_8UC1);
  render_.create(cam.height, cam.width, ten_bit ? CV_16UC1 : CV_8UC1);
}

Status SimCamera::start() {
  streaming_ = true;
  return Status::ok();
}

Status SimCamera::stop() {
  streaming_ = false;
  return Status::ok();
}

Result<hal::FrameView> SimCamera::wait(MonoNs deadline_ns) {
  if (!streaming_) return Status::error(ErrorCode::invalid_argument, "sim camera: wait() before start()");
  const auto period = static_cast<MonoNs>(timing_.frame_interval_s * 1e9);
  if (follow_ != nullptr) {
    // The follower of a synchronised pair exposes with the leader: same index.
    const std::uint32_t lead = follow_->load(std::memory_order_acquire);
    if (lead > 0 && lead - 1 > sequence_) sequence_ = lead - 1;
  } else if (timing_.real_time) {
    // Behind schedule (rendering slower than the frame rate): exposures that were
    // never read out are lost, as on a sensor whose buffers were not dequeued.
    const MonoNs now = monotonic_now_ns();
    const auto newest_done = (now - timing_.start_ns) / period - 1;
    if (newest_done > static_cast<MonoNs>(sequence_)) sequence_ = static_cast<std::uint32_t>(newest_done);
  }
  const MonoNs exposure_start = timing_.start_ns + static_cast<MonoNs>(sequence_) * period;
  if (timing_.real_time) {
    const MonoNs ready = exposure_start + period;  // read out after the exposure
    if (ready > deadline_ns) {
      sleep_until(deadline_ns);
      return Status::error(ErrorCode::timeout, "sim camera: no frame before the deadline");
    }
    sleep_until(ready);
  }
  if (fail_count_ > 0) {
    --fail_count_;
    ++sequence_;  // the exposure happened; the frame is lost
    if (exposure_counter_ != nullptr) exposure_counter_->store(sequence_, std::memory_order_release);
    return Status::error(fail_code_, "sim camera: injected %s", to_string(fail_code_).data());
  }
  const auto slot = slots_.free_slot("sim camera");
  if (!slot) return slot.status();
  if (follow_ == nullptr) strobe_.latch(sequence_);
  // The rendering stands in for the sensor; its allocations are not the appliance's.
  const AllocationCounter::Exempt simulator;
  world_.set_exposure(trajectory_, static_cast<double>(exposure_start - timing_.start_ns) * 1e-9);
  world_.render_ir(id_, strobe_.lit(sequence_), seed_ + sequence_, slots_.image(*slot));
  const hal::FrameView f = slots_.hand_out(*slot, mode_.format, exposure_start, sequence_++);
  if (exposure_counter_ != nullptr) exposure_counter_->store(sequence_, std::memory_order_release);
  return f;
}

void SimCamera::release(const hal::FrameView& frame) { slots_.release(frame); }

SimProjector::SimProjector(const geometry::PinholeCamera& projector, const SimTiming& timing, int buffers)
    : mode_{projector.width, projector.height, 1.0 / timing.frame_interval_s}, timing_(timing) {
  for (int i = 0; i < std::max(buffers, 2); ++i)
    buffers_.emplace_back(projector.height, projector.width, CV_8UC4, cv::Scalar::all(0));
  for (cv::Mat& h : history_) h.create(projector.height, projector.width, CV_8UC4);
}

bool SimProjector::frame_at(MonoNs t, cv::Mat& out, MonoNs& shown_ns, MonoNs& next_flip_ns) const {
  const std::lock_guard lock(history_mutex_);
  const auto flips = static_cast<std::size_t>(flips_);
  const std::size_t kept = std::min(flips, kHistory);
  for (std::size_t back = 0; back < kept; ++back) {
    const std::size_t i = (flips - 1 - back) % kHistory;
    if (history_ns_[i] > t) continue;
    history_[i].copyTo(out);
    shown_ns = history_ns_[i];
    next_flip_ns = back == 0 ? 0 : history_ns_[(flips - back) % kHistory];
    return true;
  }
  if (flips >= kHistory) return false;  // older than the history
  // Before the first flip the screen is black.
  out.create(buffers_[0].rows, buffers_[0].cols, CV_8UC4);
  out.setTo(cv::Scalar::all(0));
  shown_ns = 0;
  next_flip_ns = flips > 0 ? history_ns_[0] : 0;
  return true;
}

Result<hal::BackBuffer> SimProjector::acquire() {
  if (lost_) return Status::error(ErrorCode::device_lost, "sim projector: device lost");
  for (int i = 0; i < static_cast<int>(buffers_.size()); ++i) {
    if (i == front_ || i == queued_) continue;
    cv::Mat& b = buffers_[static_cast<std::size_t>(i)];
    return hal::BackBuffer{
        std::span<std::byte>(reinterpret_cast<std::byte*>(b.data), b.step[0] * static_cast<std::size_t>(b.rows)),
        b.cols, b.rows, static_cast<int>(b.step[0]), i};
  }
  return Status::error(ErrorCode::busy, "sim projector: no free buffer until the pending flip completes");
}

Status SimProjector::present(const hal::BackBuffer& buffer) {
  if (lost_) return Status::error(ErrorCode::device_lost, "sim projector: device lost");
  if (buffer.index < 0 || buffer.index >= static_cast<int>(buffers_.size()) || buffer.index == front_) {
    return Status::error(ErrorCode::invalid_argument, "sim projector: buffer %d is not a back buffer", buffer.index);
  }
  if (queued_ >= 0) return Status::error(ErrorCode::busy, "sim projector: a flip is already pending");
  queued_ = buffer.index;
  return Status::ok();
}

Status SimProjector::wait_vblank(MonoNs deadline_ns) {
  if (lost_) return Status::error(ErrorCode::device_lost, "sim projector: device lost");
  const auto period = static_cast<MonoNs>(1e9 / mode_.refresh_hz);
  MonoNs next = last_vblank_ns_ == 0 ? timing_.start_ns + period : last_vblank_ns_ + period;
  if (timing_.real_time) {
    const MonoNs now = monotonic_now_ns();
    if (next < now) next += (now - next) / period * period + period;  // vblanks we slept through
    if (next > deadline_ns) return Status::error(ErrorCode::timeout, "sim projector: no vblank before the deadline");
    sleep_until(next);
  }
  // Real time: when we actually woke (what the pacing achieved); otherwise the grid.
  last_vblank_ns_ = timing_.real_time ? std::max(next, monotonic_now_ns()) : next;
  if (queued_ >= 0) {
    front_ = queued_;
    queued_ = -1;
    const std::lock_guard lock(history_mutex_);
    const auto i = static_cast<std::size_t>(flips_) % kHistory;
    // The simulator's own copy, not the appliance's work.
    const AllocationCounter::Exempt simulator;
    buffers_[static_cast<std::size_t>(front_)].copyTo(history_[i]);
    history_ns_[i] = last_vblank_ns_;
    ++flips_;
  }
  return Status::ok();
}

SimRig::SimRig(rig::VirtualWorld description, render::SceneObject object, Trajectory trajectory, bool real_time,
               std::uint64_t seed)
    : world_(std::move(description), std::move(object)), trajectory_(std::move(trajectory)) {
  timing_.real_time = real_time;
  timing_.frame_interval_s = 1.0 / world_.rig().frame_rate_hz;
  timing_.start_ns = monotonic_now_ns();
  ir_left_ =
      std::make_unique<SimCamera>(world_, CameraId::ir_left, trajectory_, timing_, strobe_, seed, &exposure_counter_);
  ir_right_ = std::make_unique<SimCamera>(world_, CameraId::ir_right, trajectory_, timing_, strobe_, seed, nullptr,
                                          &exposure_counter_);
  projector_ = std::make_unique<SimProjector>(world_.rig().projector, timing_);
}

hal::Rig SimRig::rig() noexcept {
  hal::Rig r;
  r.ir_left = ir_left_.get();
  r.ir_right = ir_right_.get();
  r.rgb = nullptr;  // the RGB capture joins with the compensation model
  r.ir = &strobe_;
  r.out = projector_.get();
  return r;
}

geometry::RigidTransform SimRig::pose_at(MonoNs exposure_start_ns) const {
  return trajectory_.at(static_cast<double>(exposure_start_ns - timing_.start_ns) * 1e-9);
}

}  // namespace fabmark::sim
