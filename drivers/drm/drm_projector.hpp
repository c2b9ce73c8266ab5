// SPDX-License-Identifier: MIT
// A DRM/KMS output as a hal::Projector: dumb XRGB8888 buffers (2 or 3), a modeset
// at open, page flips paced by the flip-complete event (whose timestamp is the
// vblank), atomic commits where the driver has them and legacy SETCRTC +
// PAGE_FLIP otherwise, and the CRTC the card showed before restored on close.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "drivers/drm/drm_config.hpp"
#include "drivers/drm/kms_device.hpp"
#include "hal/projector.hpp"

namespace fabmark::drivers::drm {

struct FlipStats {
  std::uint64_t flips = 0;           // completed page flips
  std::uint64_t missed_vblanks = 0;  // vblanks between flips beyond the first (late presents)
  std::uint32_t last_sequence = 0;   // vblank counter of the last flip
};

class DrmProjector final : public hal::Projector {
 public:
  static constexpr int kMaxBuffers = 3;

  // `kms` is not opened yet; the projector opens, owns the session and closes it.
  static Result<std::unique_ptr<DrmProjector>> open(Sys& sys, KmsDevice& kms, const DrmConfig& config);
  ~DrmProjector() override;
  DrmProjector(const DrmProjector&) = delete;
  DrmProjector& operator=(const DrmProjector&) = delete;

  [[nodiscard]] hal::DisplayMode mode() const override { return mode_; }
  Result<hal::BackBuffer> acquire() override;
  Status present(const hal::BackBuffer& buffer) override;
  Status wait_vblank(MonoNs deadline_ns) override;
  [[nodiscard]] MonoNs last_vblank_ns() const override { return last_vblank_ns_; }

  [[nodiscard]] bool atomic() const noexcept { return atomic_; }
  [[nodiscard]] const FlipStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::uint32_t crtc_id() const noexcept { return crtc_id_; }
  [[nodiscard]] std::uint32_t connector_id() const noexcept { return connector_id_; }
  // Which buffer is on screen (the last completed flip).
  [[nodiscard]] int front() const noexcept { return front_; }

  // A copy of what the CRTC scans out, written by the card's writeback connector
  // (DrmConfig::writeback): what a person in front of the projector sees, read
  // back for a check or a remote view. Another thread asks with
  // request_scanout_copy(); the next present() carries the writeback in its page
  // flip; wait_scanout_copy() waits for the kernel's fence and shows the copy
  // until release_scanout_copy(). The frame path touches one atomic and a
  // descriptor the kernel fills: nothing is allocated, nothing waits.
  struct ScanoutCopy {
    const std::byte* pixels = nullptr;  // XRGB8888: B, G, R, X
    int width = 0;
    int height = 0;
    int stride = 0;  // bytes per line
  };
  [[nodiscard]] bool can_copy_scanout() const noexcept { return copy_.fb != 0; }
  // False without writeback, or while a copy is asked for or held.
  bool request_scanout_copy() noexcept;
  Result<ScanoutCopy> wait_scanout_copy(int timeout_ms);
  void release_scanout_copy() noexcept;

 private:
  struct Buffer {
    DumbBuffer dumb;
    std::uint32_t fb = 0;
    Mapping map;
  };

  DrmProjector(Sys& sys, KmsDevice& kms, DrmConfig config);
  Status setup();
  Status create_buffer(Buffer& b);
  Status modeset();
  void restore() noexcept;
  void teardown() noexcept;

  Sys& sys_;
  KmsDevice& kms_;
  DrmConfig config_;
  hal::DisplayMode mode_;
  drmModeModeInfo kms_mode_{};
  std::uint32_t connector_id_ = 0;
  std::uint32_t crtc_id_ = 0;
  KmsCrtc saved_crtc_;
  bool have_saved_ = false;
  bool modeset_done_ = false;
  bool atomic_ = false;
  AtomicPipe pipe_;
  std::array<Buffer, kMaxBuffers> buffers_;
  int buffer_count_ = 0;
  int front_ = -1;    // scanned out
  int pending_ = -1;  // queued flip, not yet completed
  int next_ = 0;      // round-robin start for acquire()
  // The scan-out copy: requested by another thread, in flight once a flip carried
  // it (copy_fence_ then holds the kernel's sync_file), failed if the kernel
  // refused the writeback (copy_error_ says why; the frame was flipped without it).
  enum CopyState : int { kCopyIdle, kCopyRequested, kCopyInFlight, kCopyFailed };
  Buffer copy_;
  std::atomic<int> copy_state_{kCopyIdle};
  std::int32_t copy_fence_ = -1;
  Status copy_error_;
  MonoNs last_vblank_ns_ = 0;
  FlipStats stats_;
};

}  // namespace fabmark::drivers::drm
