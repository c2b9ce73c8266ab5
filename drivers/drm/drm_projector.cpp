// SPDX-License-Identifier: MIT
// DrmProjector: drm-howto's modeset-vsync sequence (find a pipe, create dumb
// buffers, modeset, flip on each event, restore the saved CRTC) with atomic
// commits when the driver takes DRM_CLIENT_CAP_ATOMIC.
#include "drivers/drm/drm_projector.hpp"

#include <sys/mman.h>
#include <xf86drm.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "drivers/drm/drm_select.hpp"

namespace fabmark::drivers::drm {

DrmProjector::DrmProjector(Sys& sys, KmsDevice& kms, DrmConfig config)
    : sys_(sys), kms_(kms), config_(std::move(config)) {}

DrmProjector::~DrmProjector() { teardown(); }

Result<std::unique_ptr<DrmProjector>> DrmProjector::open(Sys& sys, KmsDevice& kms, const DrmConfig& config) {
  if (config.buffers < 2 || config.buffers > kMaxBuffers)
    return Status::error(ErrorCode::out_of_range, "%s: %d buffers, expected 2 (double) or 3 (triple)",
                         config.card.c_str(), config.buffers);
  std::unique_ptr<DrmProjector> p(new DrmProjector(sys, kms, config));
  Status s = p->setup();
  if (!s) return s;  // the destructor undoes whatever setup() got through
  return p;
}

Status DrmProjector::setup() {
  FABMARK_TRY(kms_.open(config_.card.c_str()));
  const char* path = kms_.path();
  auto dumb = kms_.get_cap(DRM_CAP_DUMB_BUFFER);
  if (!dumb) return dumb.status();
  if (*dumb == 0) return Status::error(ErrorCode::unsupported, "%s: no dumb buffers (DRM_CAP_DUMB_BUFFER = 0)", path);
  // Flip events carry the vblank time; fabmark compares it with camera stamps,
  // so it must be CLOCK_MONOTONIC (drm.timestamp_monotonic=0 makes it wall time).
  auto mono = kms_.get_cap(DRM_CAP_TIMESTAMP_MONOTONIC);
  if (!mono) return mono.status();
  if (*mono == 0)
    return Status::error(ErrorCode::unsupported,
                         "%s: vblank timestamps are not CLOCK_MONOTONIC "
                         "(DRM_CAP_TIMESTAMP_MONOTONIC = 0; drop drm.timestamp_monotonic=0)",
                         path);

  auto res = kms_.resources();
  if (!res) return res.status();
  std::vector<KmsConnector> connectors;
  for (const auto id : res->connectors) {
    auto c = kms_.connector(id);
    if (!c) return c.status();
    connectors.push_back(std::move(*c));
  }
  auto index = pick_connector(connectors, config_, path);
  if (!index) return index.status();
  const KmsConnector& conn = connectors[*index];
  auto m = pick_mode(conn, config_, path);
  if (!m) return m.status();
  kms_mode_ = *m;
  mode_ = {kms_mode_.hdisplay, kms_mode_.vdisplay, refresh_hz(kms_mode_)};
  connector_id_ = conn.id;
  auto crtc = pick_crtc(kms_, *res, conn);
  if (!crtc) return crtc.status();
  crtc_id_ = *crtc;

  // What was on screen before us, to put back on exit (drm-howto: modeset_cleanup).
  auto saved = kms_.crtc(crtc_id_);
  if (!saved) return saved.status();
  saved_crtc_ = *saved;
  have_saved_ = true;

  buffer_count_ = config_.buffers;
  for (int i = 0; i < buffer_count_; ++i) FABMARK_TRY(create_buffer(buffers_[i]));

  if (config_.allow_atomic && kms_.enable_atomic()) {
    auto pipe = kms_.atomic_pipe(crtc_id_, connector_id_);
    if (pipe) {
      pipe_ = *pipe;
      atomic_ = true;
    }
    // No usable pipe: stay legacy. The cap stays set, which legacy ioctls tolerate.
  }
  if (config_.writeback) {
    if (!atomic_)
      return Status::error(ErrorCode::unsupported,
                           "%s: a scan-out copy needs atomic KMS (writeback connectors), which this card does not "
                           "offer%s",
                           path, config_.allow_atomic ? "" : " with atomic forced off");
    Status wb = kms_.attach_writeback(pipe_);
    if (!wb) return wb.prefix("scan-out copy: ");
    FABMARK_TRY(create_buffer(copy_));
  }
  return modeset();
}

Status DrmProjector::create_buffer(Buffer& b) {
  auto dumb = kms_.create_dumb(static_cast<std::uint32_t>(mode_.width), static_cast<std::uint32_t>(mode_.height));
  if (!dumb) return dumb.status();
  b.dumb = *dumb;
  auto fb = kms_.add_fb(static_cast<std::uint32_t>(mode_.width), static_cast<std::uint32_t>(mode_.height), b.dumb.pitch,
                        b.dumb.handle);
  if (!fb) return fb.status();
  b.fb = *fb;
  auto offset = kms_.map_dumb(b.dumb.handle);
  if (!offset) return offset.status();
  void* p = sys_.mmap(b.dumb.size, PROT_READ | PROT_WRITE, MAP_SHARED, kms_.fd(), static_cast<off_t>(*offset));
  if (p == MAP_FAILED) return sys_error(kms_.path(), "mmap(dumb buffer)", errno);
  b.map = Mapping(sys_, p, b.dumb.size);
  std::memset(p, 0, b.dumb.size);  // start black, not with another client's leftovers
  return Status::ok();
}

Status DrmProjector::modeset() {
  Status s = atomic_ ? kms_.atomic_commit(pipe_, buffers_[0].fb, &kms_mode_, 0)
                     : kms_.set_crtc(crtc_id_, buffers_[0].fb, 0, 0, &connector_id_, 1, &kms_mode_);
  if (!s) return s;
  modeset_done_ = true;
  front_ = 0;
  next_ = 1;
  return Status::ok();
}

Result<hal::BackBuffer> DrmProjector::acquire() {
  for (int k = 0; k < buffer_count_; ++k) {
    const int i = (next_ + k) % buffer_count_;
    if (i == front_ || i == pending_) continue;
    Buffer& b = buffers_[i];
    hal::BackBuffer out;
    out.pixels = std::span<std::byte>(b.map.data(), static_cast<std::size_t>(b.dumb.pitch) * mode_.height);
    out.width = mode_.width;
    out.height = mode_.height;
    out.stride = static_cast<int>(b.dumb.pitch);
    out.index = i;
    next_ = (i + 1) % buffer_count_;
    return out;
  }
  return Status::error(ErrorCode::busy, "%s: all %d buffers on screen or queued; wait_vblank() first", kms_.path(),
                       buffer_count_);
}

Status DrmProjector::present(const hal::BackBuffer& buffer) {
  if (buffer.index < 0 || buffer.index >= buffer_count_)
    return Status::error(ErrorCode::invalid_argument, "%s: buffer index %d not one of %d", kms_.path(), buffer.index,
                         buffer_count_);
  if (pending_ >= 0)
    return Status::error(ErrorCode::busy, "%s: a page flip is still pending on CRTC %u", kms_.path(), crtc_id_);
  if (buffer.index == front_) return Status::ok();  // already on screen
  const std::uint64_t tag = static_cast<std::uint64_t>(buffer.index) + 1;
  // EBUSY from either path means the kernel still has a flip queued on the CRTC
  // (another client, or our own event not yet read); the caller retries after a vblank.
  const std::uint32_t fb = buffers_[buffer.index].fb;
  if (atomic_ && copy_state_.load(std::memory_order_acquire) == kCopyRequested) {
    Status s = kms_.atomic_flip_writeback(pipe_, fb, tag, copy_.fb, &copy_fence_);
    if (s) {
      copy_state_.store(kCopyInFlight, std::memory_order_release);
      pending_ = buffer.index;
      return Status::ok();
    }
    if (s.code() == ErrorCode::busy) return s;
    // The writeback was refused: the frame still goes on screen, the copy reports why.
    copy_error_ = s;
    copy_state_.store(kCopyFailed, std::memory_order_release);
  }
  FABMARK_TRY(atomic_ ? kms_.atomic_commit(pipe_, fb, nullptr, tag) : kms_.page_flip(crtc_id_, fb, tag));
  pending_ = buffer.index;
  return Status::ok();
}

bool DrmProjector::request_scanout_copy() noexcept {
  int idle = kCopyIdle;
  return can_copy_scanout() && copy_state_.compare_exchange_strong(idle, kCopyRequested, std::memory_order_acq_rel);
}

Result<DrmProjector::ScanoutCopy> DrmProjector::wait_scanout_copy(int timeout_ms) {
  const MonoNs deadline = sys_.now_ns() + ms_to_ns(timeout_ms);
  // Until a page flip has carried the request: the next frame, unless the loop stalls.
  int state = copy_state_.load(std::memory_order_acquire);
  while (state == kCopyRequested) {
    if (sys_.now_ns() >= deadline)
      return Status::error(ErrorCode::timeout, "%s: no frame was presented within %d ms to carry the scan-out copy",
                           kms_.path(), timeout_ms);
    sys_.sleep_until_ns(sys_.now_ns() + ms_to_ns(2));
    state = copy_state_.load(std::memory_order_acquire);
  }
  if (state == kCopyFailed) return Status(copy_error_).prefix("scan-out copy: ");
  if (state != kCopyInFlight)
    return Status::error(ErrorCode::invalid_argument, "%s: no scan-out copy was requested", kms_.path());
  if (copy_fence_ >= 0) {
    for (;;) {
      const MonoNs now = sys_.now_ns();
      if (now >= deadline)
        return Status::error(ErrorCode::timeout, "%s: the writeback fence did not signal within %d ms", kms_.path(),
                             timeout_ms);
      pollfd p{copy_fence_, POLLIN, 0};
      const int r = sys_.poll(&p, 1, static_cast<int>((deadline - now + 999'999) / 1'000'000));
      if (r == -1 && errno == EINTR) continue;
      if (r == -1) return sys_error(kms_.path(), "poll(writeback fence)", errno);
      if (r == 1) break;
    }
  }
  ScanoutCopy c;
  c.pixels = copy_.map.data();
  c.width = mode_.width;
  c.height = mode_.height;
  c.stride = static_cast<int>(copy_.dumb.pitch);
  return c;
}

void DrmProjector::release_scanout_copy() noexcept {
  const int state = copy_state_.load(std::memory_order_acquire);
  if (state != kCopyInFlight && state != kCopyFailed) return;
  if (copy_fence_ >= 0) static_cast<void>(sys_.close(copy_fence_));
  copy_fence_ = -1;
  copy_state_.store(kCopyIdle, std::memory_order_release);
}

Status DrmProjector::wait_vblank(MonoNs deadline_ns) {
  while (pending_ >= 0) {
    const MonoNs now = sys_.now_ns();
    if (now >= deadline_ns)
      return Status::error(ErrorCode::timeout, "%s: page flip on CRTC %u not completed before the deadline",
                           kms_.path(), crtc_id_);
    pollfd p{kms_.fd(), POLLIN, 0};
    const int ms = static_cast<int>(std::min<MonoNs>((deadline_ns - now + 999'999) / 1'000'000, 60'000));
    const int r = sys_.poll(&p, 1, ms);
    if (r == -1) {
      if (errno == EINTR) continue;
      return sys_error(kms_.path(), "poll", errno);
    }
    if (r == 0) continue;  // the deadline check above reports it
    if ((p.revents & (POLLERR | POLLHUP)) != 0 && (p.revents & POLLIN) == 0)
      return Status::error(ErrorCode::device_lost, "%s: poll: POLLERR/POLLHUP on the card", kms_.path());
    FlipEvent events[8];
    auto n = kms_.read_flips(events, 8);
    if (!n) return n.status();
    for (int i = 0; i < *n; ++i) {
      const FlipEvent& e = events[i];
      if (e.crtc_id != 0 && e.crtc_id != crtc_id_) continue;
      const int index = static_cast<int>(e.user_data) - 1;
      if (index != pending_) continue;
      if (stats_.flips > 0 && e.sequence > stats_.last_sequence + 1)
        stats_.missed_vblanks += e.sequence - stats_.last_sequence - 1;
      stats_.last_sequence = e.sequence;
      ++stats_.flips;
      last_vblank_ns_ = e.vblank_ns;
      front_ = pending_;
      pending_ = -1;
    }
  }
  return Status::ok();
}

void DrmProjector::restore() noexcept {
  if (!modeset_done_ || !have_saved_) return;
  if (saved_crtc_.fb_id != 0 && saved_crtc_.mode_valid) {
    // The framebuffer belongs to whoever showed it (fbcon, a splash); it outlives us.
    static_cast<void>(kms_.set_crtc(saved_crtc_.id, saved_crtc_.fb_id, saved_crtc_.x, saved_crtc_.y, &connector_id_, 1,
                                    &saved_crtc_.mode));
  } else {
    // Nothing was shown: switch the CRTC off rather than leave our last frame lit.
    static_cast<void>(kms_.set_crtc(crtc_id_, 0, 0, 0, nullptr, 0, nullptr));
  }
}

void DrmProjector::teardown() noexcept {
  if (kms_.fd() < 0) return;
  // A buffer still queued for scanout must not be freed under the display engine.
  if (pending_ >= 0) static_cast<void>(wait_vblank(sys_.now_ns() + ms_to_ns(100)));
  restore();
  if (copy_fence_ >= 0) static_cast<void>(sys_.close(copy_fence_));
  copy_fence_ = -1;
  for (int i = 0; i <= kMaxBuffers; ++i) {
    Buffer& b = i < kMaxBuffers ? buffers_[i] : copy_;
    b.map.reset();
    if (b.fb != 0) kms_.remove_fb(b.fb);
    if (b.dumb.handle != 0) kms_.destroy_dumb(b.dumb.handle);
    b = Buffer{};
  }
  kms_.close();
}

}  // namespace fabmark::drivers::drm
