// SPDX-License-Identifier: MIT
// V4l2Camera: open, negotiate, map, stream, recover. The order of ioctls follows
// the V4L2 spec's streaming I/O chapter: QUERYCAP, S_FMT, S_PARM, REQBUFS,
// QUERYBUF + mmap, QBUF, STREAMON, then DQBUF/QBUF in a poll loop.
#include "drivers/v4l2/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "drivers/v4l2/v4l2_format.hpp"

namespace fabmark::drivers::v4l2 {
namespace {

// FrameView::slot carries the buffer index and the open generation, so a frame
// released after a reopen cannot re-queue a buffer of the new device.
constexpr std::uint32_t kGenerationMask = 0x00ffffff;
int encode_slot(std::uint32_t generation, int index) {
  return static_cast<int>((generation & kGenerationMask) * V4l2Camera::kMaxSlots) + index;
}

MonoNs timeval_ns(const timeval& tv) {
  return static_cast<MonoNs>(tv.tv_sec) * 1'000'000'000 + static_cast<MonoNs>(tv.tv_usec) * 1000;
}

}  // namespace

V4l2Camera::V4l2Camera(Sys& sys, V4l2Config config)
    : sys_(sys), config_(std::move(config)), mode_(config_.mode), backoff_ns_(config_.reopen_backoff_ns) {}

V4l2Camera::~V4l2Camera() { close_device(); }

Result<std::unique_ptr<V4l2Camera>> V4l2Camera::open(Sys& sys, const V4l2Config& config) {
  if (config.path.empty()) return Status::error(ErrorCode::invalid_argument, "v4l2: camera path is empty");
  if (config.buffer_count < 1 || config.buffer_count > kMaxSlots)
    return Status::error(ErrorCode::out_of_range, "%s: buffer count %d outside 1..%d", config.path.c_str(),
                         config.buffer_count, kMaxSlots);
  std::unique_ptr<V4l2Camera> camera(new V4l2Camera(sys, config));
  Status s = camera->open_device();
  if (!s) {
    camera->close_device();
    return s;
  }
  return camera;
}

Status V4l2Camera::open_device() {
  // Non-blocking: DQBUF returns EAGAIN instead of sleeping, poll() owns the wait.
  const int fd = sys_.open(path(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return open_error(path(), errno, "video");
  fd_ = UniqueFd(sys_, fd);

  v4l2_capability cap{};
  if (xioctl(sys_, fd, VIDIOC_QUERYCAP, &cap) == -1) {
    Status s = sys_error(path(), "VIDIOC_QUERYCAP", errno);
    if (errno == ENOTTY) s.prefix("not a V4L2 device: ");
    return s;
  }
  // device_caps describes this node; capabilities the whole physical device.
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  std::memcpy(card_, cap.card, sizeof card_ - 1);
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    const bool mplane = (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0;
    return Status::error(ErrorCode::unsupported, "%s (%s): not a single-planar video capture node%s", path(), card_,
                         mplane ? " (multi-planar API only)" : "");
  }
  if ((caps & V4L2_CAP_STREAMING) == 0)
    return Status::error(ErrorCode::unsupported, "%s (%s): no streaming I/O (V4L2_CAP_STREAMING)", path(), card_);

  if (config_.input >= 0) {
    int input = config_.input;
    if (xioctl(sys_, fd, VIDIOC_S_INPUT, &input) == -1) {
      Status s = sys_error(path(), "VIDIOC_S_INPUT", errno);
      return s.prefix("input %d: ", config_.input);
    }
  }
  FABMARK_TRY(negotiate_format());
  FABMARK_TRY(negotiate_interval());
  auto applied = apply_controls(sys_, fd, path(), config_);
  if (!applied) return applied.status();
  controls_ = *applied;
  return map_buffers();
}

void V4l2Camera::offered_formats(char* out, std::size_t cap) const {
  std::size_t used = 0;
  out[0] = '\0';
  // Bounded: a driver lists a handful of formats; 32 is far beyond any camera's.
  for (std::uint32_t i = 0; i < 32; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(sys_, fd_.get(), VIDIOC_ENUM_FMT, &d) == -1) break;
    char f[5];
    const int n = std::snprintf(out + used, cap - used, "%s%s", i ? ", " : "", fourcc_text(d.pixelformat, f));
    if (n < 0 || static_cast<std::size_t>(n) >= cap - used) break;
    used += static_cast<std::size_t>(n);
  }
  if (used == 0) std::snprintf(out, cap, "nothing VIDIOC_ENUM_FMT lists");
}

Status V4l2Camera::negotiate_format() {
  const std::uint32_t want = fourcc_of(config_.mode.format);
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(config_.mode.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(config_.mode.height);
  fmt.fmt.pix.pixelformat = want;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(sys_, fd_.get(), VIDIOC_S_FMT, &fmt) == -1) return sys_error(path(), "VIDIOC_S_FMT", errno);
  // S_FMT never fails for an unknown format: the driver substitutes its own and
  // returns it, so the answer is what must be checked.
  if (fmt.fmt.pix.pixelformat != want) {
    char a[5], b[5];
    char offered[96];
    offered_formats(offered, sizeof offered);
    return Status::error(ErrorCode::unsupported,
                         "%s (%s): format %s not offered (VIDIOC_S_FMT substituted %s); the camera offers %s", path(),
                         card_, fourcc_text(want, a), fourcc_text(fmt.fmt.pix.pixelformat, b), offered);
  }
  if (static_cast<int>(fmt.fmt.pix.width) != config_.mode.width ||
      static_cast<int>(fmt.fmt.pix.height) != config_.mode.height) {
    return Status::error(ErrorCode::unsupported, "%s (%s): VIDIOC_S_FMT: asked for %dx%d, driver chose %ux%u", path(),
                         card_, config_.mode.width, config_.mode.height, fmt.fmt.pix.width, fmt.fmt.pix.height);
  }
  const int min_stride = config_.mode.width * hal::bytes_per_pixel(config_.mode.format);
  stride_ = std::max(static_cast<int>(fmt.fmt.pix.bytesperline), min_stride);
  image_bytes_ = static_cast<std::uint32_t>(stride_) * fmt.fmt.pix.height;
  return Status::ok();
}

Status V4l2Camera::negotiate_interval() {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(sys_, fd_.get(), VIDIOC_G_PARM, &parm) == -1) {
    // Many sensors have a fixed rate and no G_PARM; keep the configured interval.
    if (errno == ENOTTY || errno == EINVAL) return Status::ok();
    return sys_error(path(), "VIDIOC_G_PARM", errno);
  }
  if ((parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) == 0) return Status::ok();
  const double interval = config_.mode.frame_interval_s;
  if (!(interval > 0.0))
    return Status::error(ErrorCode::invalid_argument, "%s: frame interval %g s must be > 0", path(), interval);
  // 1/1000 s steps over a 1000 numerator keep integer rates (1/60 -> 1000/60000) exact.
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(1000.0 / interval));
  if (xioctl(sys_, fd_.get(), VIDIOC_S_PARM, &parm) == -1) return sys_error(path(), "VIDIOC_S_PARM", errno);
  const auto& tpf = parm.parm.capture.timeperframe;
  if (tpf.denominator != 0 && tpf.numerator != 0) mode_.frame_interval_s = double(tpf.numerator) / tpf.denominator;
  return Status::ok();
}

Status V4l2Camera::map_buffers() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(config_.buffer_count);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(sys_, fd_.get(), VIDIOC_REQBUFS, &req) == -1) return sys_error(path(), "VIDIOC_REQBUFS", errno);
  if (static_cast<int>(req.count) < config_.min_buffers)
    return Status::error(ErrorCode::unsupported, "%s: VIDIOC_REQBUFS: asked for %d buffers, driver gave %u (< %d)",
                         path(), config_.buffer_count, req.count, config_.min_buffers);
  buffer_count_ = std::min(static_cast<int>(req.count), kMaxSlots);
  for (int i = 0; i < buffer_count_; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<std::uint32_t>(i);
    if (xioctl(sys_, fd_.get(), VIDIOC_QUERYBUF, &buf) == -1) return sys_error(path(), "VIDIOC_QUERYBUF", errno);
    if (buf.length < image_bytes_)
      return Status::error(ErrorCode::internal, "%s: buffer %d holds %u bytes, the format needs %u", path(), i,
                           buf.length, image_bytes_);
    void* p = sys_.mmap(buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), buf.m.offset);
    if (p == MAP_FAILED) return sys_error(path(), "mmap", errno);
    slots_[i].map = Mapping(sys_, p, buf.length);
    slots_[i].queued = false;
    slots_[i].held = false;
    slots_[i].generation = generation_;
  }
  return Status::ok();
}

void V4l2Camera::close_device() noexcept {
  if (fd_.valid()) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(sys_, fd_.get(), VIDIOC_STREAMOFF, &type);  // may fail on a vanished device; close frees all
  }
  for (int i = 0; i < kMaxSlots; ++i) {
    Slot& s = slots_[i];
    if (s.held && s.map.data() != nullptr) {
      // A frame still held from an earlier loss is two devices old by now; the
      // pipeline releases frames within a frame time, so that mapping goes.
      retired_[i] = std::move(s);
    }
    // The slot is reset to a known empty state, moved from or not.
    s.map.reset();  // NOLINT(bugprone-use-after-move)
    s.queued = false;
    s.held = false;
  }
  // Buffers are freed by the kernel when the last mapping and the fd are gone.
  fd_.reset();
  buffer_count_ = 0;
  ++generation_;
}

Status V4l2Camera::queue(int index) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = static_cast<std::uint32_t>(index);
  // vb2 refuses QBUF with EIO once the queue is broken (vb2_queue_error), as it
  // does DQBUF: a released frame re-queued may be the first to find out, so the
  // errno is kept for stream_broken().
  buffer_errno_ = 0;
  if (xioctl(sys_, fd_.get(), VIDIOC_QBUF, &buf) == -1) {
    buffer_errno_ = errno;
    return sys_error(path(), "VIDIOC_QBUF", buffer_errno_);
  }
  slots_[index].queued = true;
  return Status::ok();
}

Status V4l2Camera::stream_on() {
  for (int i = 0; i < buffer_count_; ++i) {
    if (!slots_[i].queued && !slots_[i].held) FABMARK_TRY(queue(i));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(sys_, fd_.get(), VIDIOC_STREAMON, &type) == -1) return sys_error(path(), "VIDIOC_STREAMON", errno);
  have_sequence_ = false;
  return Status::ok();
}

Status V4l2Camera::start() {
  if (streaming_) return Status::ok();
  if (!lost_) {
    Status s = stream_on();
    if (!s) return stream_broken(s) ? lose(s) : s;
  }
  streaming_ = true;  // a lost device is reopened and started by wait()
  return Status::ok();
}

Status V4l2Camera::stop() {
  if (!streaming_) return Status::ok();
  streaming_ = false;
  if (lost_) return Status::ok();
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(sys_, fd_.get(), VIDIOC_STREAMOFF, &type) == -1) {
    Status s = sys_error(path(), "VIDIOC_STREAMOFF", errno);
    return s.code() == ErrorCode::device_lost ? lose(s) : s;
  }
  // STREAMOFF returns every buffer to userspace, dequeued.
  for (auto& s : slots_) s.queued = false;
  return Status::ok();
}

Status V4l2Camera::lose(const Status& why) {
  close_device();
  lost_ = true;
  last_loss_ = why;
  loss_cause_ = why;
  attempts_since_loss_ = 0;
  backoff_ns_ = config_.reopen_backoff_ns;
  next_reopen_ns_ = sys_.now_ns() + backoff_ns_;
  // Whatever broke it (an unplug, EIO from a broken queue), the camera is closed
  // now and reopened by a later wait(): device_lost tells the caller so, which an
  // io_error would not (the appliance would count a missed frame and its
  // supervisor never hear of the loss).
  if (why.code() == ErrorCode::device_lost) return why;
  return Status::error(ErrorCode::device_lost, "%s", why.c_str());
}

Status V4l2Camera::reopen(MonoNs deadline_ns) {
  for (;;) {
    const MonoNs now = sys_.now_ns();
    if (now < next_reopen_ns_) {
      if (next_reopen_ns_ > deadline_ns) {
        sys_.sleep_until_ns(deadline_ns);
        // The cause first: the failed reopens after it tell less (EBUSY while the
        // old stream's buffers are still mapped, ENOENT while it re-enumerates).
        if (attempts_since_loss_ == 0)
          return Status::error(ErrorCode::device_lost, "%s: lost, reopening in %.0f ms: %s", path(),
                               ns_to_ms(next_reopen_ns_ - deadline_ns), loss_cause_.c_str());
        return Status::error(ErrorCode::device_lost,
                             "%s: lost (%s); %llu reopen attempts, next in %.0f ms; the last: %s", path(),
                             loss_cause_.c_str(), static_cast<unsigned long long>(attempts_since_loss_),
                             ns_to_ms(next_reopen_ns_ - deadline_ns), last_loss_.c_str());
      }
      sys_.sleep_until_ns(next_reopen_ns_);
    }
    ++stats_.reopen_attempts;
    ++attempts_since_loss_;
    Status s = open_device();
    if (s && streaming_) s = stream_on();
    if (s) {
      lost_ = false;
      ++stats_.reopens;
      backoff_ns_ = config_.reopen_backoff_ns;
      return Status::ok();
    }
    close_device();
    last_loss_ = s;
    // Doubling back-off: a camera re-enumerating on USB takes hundreds of ms and
    // hammering open() meanwhile only burns the frame budget.
    backoff_ns_ = std::min(backoff_ns_ * 2, config_.reopen_backoff_max_ns);
    next_reopen_ns_ = sys_.now_ns() + backoff_ns_;
    if (sys_.now_ns() >= deadline_ns) {
      return Status::error(ErrorCode::device_lost, "%s: lost (%s); reopen attempt %llu failed: %s", path(),
                           loss_cause_.c_str(), static_cast<unsigned long long>(attempts_since_loss_), s.c_str());
    }
  }
}

Result<hal::FrameView> V4l2Camera::dequeue() {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buffer_errno_ = 0;
  if (xioctl(sys_, fd_.get(), VIDIOC_DQBUF, &buf) == -1) {
    buffer_errno_ = errno;
    return sys_error(path(), "VIDIOC_DQBUF", buffer_errno_);
  }
  const int index = static_cast<int>(buf.index);
  if (index < 0 || index >= buffer_count_)
    return Status::error(ErrorCode::internal, "%s: VIDIOC_DQBUF returned buffer %d of %d", path(), index,
                         buffer_count_);
  Slot& slot = slots_[index];
  slot.queued = false;
  if ((buf.flags & V4L2_BUF_FLAG_ERROR) != 0) {
    // The driver flagged a corrupt frame (e.g. a USB packet lost): recycle it and
    // count it as dropped rather than hand the pipeline bad pixels.
    ++stats_.dropped;
    Status s = queue(index);
    if (!s) return s;
    return Status::error(ErrorCode::busy, "%s: frame %u flagged V4L2_BUF_FLAG_ERROR", path(), buf.sequence);
  }
  if (have_sequence_ && buf.sequence > last_sequence_ + 1) stats_.dropped += buf.sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = buf.sequence;

  MonoNs stamp = timeval_ns(buf.timestamp);
  if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    // Not CLOCK_MONOTONIC (UNKNOWN or COPY): our dequeue time is the best we know.
    stamp = sys_.now_ns();
  } else if ((buf.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) != V4L2_BUF_FLAG_TSTAMP_SRC_SOE) {
    // End-of-frame stamps (the default source): exposure began about one frame
    // interval before the last line arrived.
    stamp -= static_cast<MonoNs>(mode_.frame_interval_s * 1e9);
  }
  slot.held = true;
  ++stats_.frames;
  FrameView f;
  f.pixels = std::span<const std::byte>(slot.map.data(), std::min<std::size_t>(image_bytes_, slot.map.size()));
  f.width = mode_.width;
  f.height = mode_.height;
  f.stride = stride_;
  f.format = mode_.format;
  f.exposure_start_ns = stamp;
  // The manual exposure the rig file set; without one the camera chooses and the
  // consumer assumes (CompensationStageConfig::rgb_exposure_ns).
  f.exposure_ns = config_.exposure_us ? static_cast<MonoNs>(*config_.exposure_us) * 1000 : 0;
  f.sequence = buf.sequence;
  f.slot = encode_slot(slot.generation, index);
  return f;
}

Result<hal::FrameView> V4l2Camera::wait(MonoNs deadline_ns) {
  if (!streaming_) return Status::error(ErrorCode::invalid_argument, "%s: wait() before start()", path());
  for (;;) {
    if (lost_) FABMARK_TRY(reopen(deadline_ns));
    // A release() whose QBUF failed (ENOMEM, say) left its buffer with us; give it
    // back here, where the error can be reported, so the queue does not shrink.
    for (int i = 0; i < buffer_count_; ++i) {
      if (slots_[i].queued || slots_[i].held) continue;
      Status s = queue(i);
      if (!s) return stream_broken(s) ? lose(s) : s;
    }
    auto frame = dequeue();
    if (frame) return frame;
    if (stream_broken(frame.status())) return lose(frame.status());
    if (frame.status().code() != ErrorCode::busy) return frame.status();

    const MonoNs now = sys_.now_ns();
    if (now >= deadline_ns) return Status::error(ErrorCode::timeout, "%s: no frame before the deadline", path());
    pollfd p{fd_.get(), POLLIN, 0};
    const MonoNs left = deadline_ns - now;
    const int ms = static_cast<int>(std::min<MonoNs>((left + 999'999) / 1'000'000, 60'000));
    const int r = sys_.poll(&p, 1, ms);
    if (r == -1) {
      if (errno == EINTR) continue;
      return sys_error(path(), "poll", errno);
    }
    if (r == 0) return Status::error(ErrorCode::timeout, "%s: no frame before the deadline", path());
    if ((p.revents & (POLLERR | POLLHUP)) != 0 && (p.revents & POLLIN) == 0) {
      // vb2 signals POLLERR when the queue is broken or the node unregistered;
      // DQBUF tells which (ENODEV for a vanished device).
      auto again = dequeue();
      if (again) return again;
      if (stream_broken(again.status())) return lose(again.status());
      Status s = again.status();
      return s.prefix("poll reported POLLERR: ");
    }
  }
}

void V4l2Camera::release(const FrameView& frame) {
  if (frame.slot < 0) return;
  const int index = frame.slot % kMaxSlots;
  const auto generation = static_cast<std::uint32_t>(frame.slot / kMaxSlots);
  if (retired_[index].held && (retired_[index].generation & kGenerationMask) == generation) {
    retired_[index].map.reset();
    retired_[index].held = false;
    return;
  }
  Slot& slot = slots_[index];
  if (!slot.held || (slot.generation & kGenerationMask) != generation) return;  // stale or double release
  slot.held = false;
  if (!streaming_ || lost_) return;
  Status s = queue(index);
  // release() cannot report; a lost device shows up at the next wait().
  if (!s && stream_broken(s)) static_cast<void>(lose(s));
}

}  // namespace fabmark::drivers::v4l2
