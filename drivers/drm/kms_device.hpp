// SPDX-License-Identifier: MIT
// The KMS calls the projector makes, as one interface over an open DRM card:
// LibdrmDevice calls libdrm, unit tests a mock (a page flip that returns EBUSY,
// a card without atomic). Every failing call returns a Status naming the card,
// the libdrm call and the kernel's errno text.
#pragma once

#include <xf86drmMode.h>

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/sys/sys.hpp"
#include "platform/status.hpp"

namespace fabmark::drivers::drm {

struct KmsResources {
  std::vector<std::uint32_t> connectors;
  std::vector<std::uint32_t> encoders;
  std::vector<std::uint32_t> crtcs;
};

struct KmsConnector {
  std::uint32_t id = 0;
  std::uint32_t type = 0;     // DRM_MODE_CONNECTOR_*
  std::uint32_t type_id = 0;  // the N in "HDMI-A-N"
  bool connected = false;
  std::uint32_t encoder_id = 0;  // current encoder, 0 if none
  std::vector<std::uint32_t> encoders;
  std::vector<drmModeModeInfo> modes;
};

struct KmsEncoder {
  std::uint32_t id = 0;
  std::uint32_t crtc_id = 0;
  std::uint32_t possible_crtcs = 0;  // bit i: the i-th CRTC of KmsResources::crtcs
};

struct KmsCrtc {
  std::uint32_t id = 0;
  std::uint32_t fb_id = 0;
  std::uint32_t x = 0;
  std::uint32_t y = 0;
  bool mode_valid = false;
  drmModeModeInfo mode{};
};

struct DumbBuffer {
  std::uint32_t handle = 0;
  std::uint32_t pitch = 0;
  std::uint64_t size = 0;
};

// Property ids of the objects an atomic page flip touches.
struct AtomicPipe {
  std::uint32_t plane = 0;
  std::uint32_t crtc = 0;
  std::uint32_t connector = 0;
  std::uint32_t plane_fb_id = 0, plane_crtc_id = 0;
  std::uint32_t plane_src_x = 0, plane_src_y = 0, plane_src_w = 0, plane_src_h = 0;
  std::uint32_t plane_crtc_x = 0, plane_crtc_y = 0, plane_crtc_w = 0, plane_crtc_h = 0;
  std::uint32_t crtc_mode_id = 0, crtc_active = 0;
  std::uint32_t connector_crtc_id = 0;
  // The writeback connector that copies what the CRTC scans out (0: none attached;
  // see KmsDevice::attach_writeback) and its property ids.
  std::uint32_t writeback = 0;
  std::uint32_t writeback_crtc_id = 0, writeback_fb_id = 0, writeback_out_fence_ptr = 0;
};

// A completed page flip, from the DRM event.
struct FlipEvent {
  std::uint32_t crtc_id = 0;
  std::uint32_t sequence = 0;  // vblank counter
  MonoNs vblank_ns = 0;        // CLOCK_MONOTONIC (DRM_CAP_TIMESTAMP_MONOTONIC)
  std::uint64_t user_data = 0;
};

class KmsDevice {
 public:
  virtual ~KmsDevice() = default;
  virtual Status open(const char* path) = 0;
  virtual void close() noexcept = 0;
  [[nodiscard]] virtual int fd() const = 0;
  [[nodiscard]] virtual const char* path() const = 0;

  virtual Result<std::uint64_t> get_cap(std::uint64_t cap) = 0;
  virtual Result<KmsResources> resources() = 0;
  virtual Result<KmsConnector> connector(std::uint32_t id) = 0;
  virtual Result<KmsEncoder> encoder(std::uint32_t id) = 0;
  virtual Result<KmsCrtc> crtc(std::uint32_t id) = 0;

  virtual Result<DumbBuffer> create_dumb(std::uint32_t width, std::uint32_t height) = 0;  // 32 bpp
  virtual Result<std::uint64_t> map_dumb(std::uint32_t handle) = 0;                       // mmap offset on fd()
  virtual void destroy_dumb(std::uint32_t handle) noexcept = 0;
  virtual Result<std::uint32_t> add_fb(std::uint32_t width, std::uint32_t height, std::uint32_t pitch,
                                       std::uint32_t handle) = 0;  // XRGB8888
  virtual void remove_fb(std::uint32_t fb_id) noexcept = 0;

  // Legacy KMS. `mode` null and no connectors disables the CRTC.
  virtual Status set_crtc(std::uint32_t crtc_id, std::uint32_t fb_id, std::uint32_t x, std::uint32_t y,
                          const std::uint32_t* connectors, int count, const drmModeModeInfo* mode) = 0;
  virtual Status page_flip(std::uint32_t crtc_id, std::uint32_t fb_id, std::uint64_t user_data) = 0;

  // Atomic KMS: enable_atomic() asks for DRM_CLIENT_CAP_ATOMIC (fails on legacy-only
  // drivers); atomic_pipe() finds the CRTC's primary plane and the property ids.
  virtual Status enable_atomic() = 0;
  virtual Result<AtomicPipe> atomic_pipe(std::uint32_t crtc_id, std::uint32_t connector_id) = 0;
  // Shows `fb_id` full-screen on the pipe. With `mode` it is a modeset (blocking,
  // ALLOW_MODESET); without, a non-blocking page flip with an event.
  virtual Status atomic_commit(const AtomicPipe& pipe, std::uint32_t fb_id, const drmModeModeInfo* mode,
                               std::uint64_t user_data) = 0;

  // Writeback (DRM_CLIENT_CAP_WRITEBACK_CONNECTORS): finds a writeback connector
  // whose encoder can take `pipe`'s CRTC and fills pipe.writeback*; the next
  // modeset routes it to the CRTC. Cards without one (most PC GPUs; vkms and many
  // SoC display engines have one) answer unsupported, as the base class does.
  virtual Status attach_writeback(AtomicPipe& pipe) {
    (void)pipe;
    return Status::error(ErrorCode::unsupported, "%s: no writeback connectors on this card", path());
  }
  // A page flip (as atomic_commit without a mode) that also has the composed
  // frame written into `writeback_fb` (XRGB8888, the mode's size); the kernel
  // stores a sync_file descriptor in *out_fence that signals once it is written.
  virtual Status atomic_flip_writeback(const AtomicPipe& pipe, std::uint32_t fb_id, std::uint64_t user_data,
                                       std::uint32_t writeback_fb, std::int32_t* out_fence) {
    (void)pipe, (void)fb_id, (void)user_data, (void)writeback_fb, (void)out_fence;
    return Status::error(ErrorCode::unsupported, "%s: no writeback connectors on this card", path());
  }

  // Reads what the card has queued (call when poll() says readable); appends
  // completed flips to `out` (at most `capacity`) and returns how many.
  virtual Result<int> read_flips(FlipEvent* out, int capacity) = 0;
};

class LibdrmDevice final : public KmsDevice {
 public:
  explicit LibdrmDevice(Sys& sys) : sys_(sys) {}
  ~LibdrmDevice() override { close(); }
  LibdrmDevice(const LibdrmDevice&) = delete;
  LibdrmDevice& operator=(const LibdrmDevice&) = delete;

  Status open(const char* path) override;
  void close() noexcept override;
  [[nodiscard]] int fd() const override { return fd_.get(); }
  [[nodiscard]] const char* path() const override { return path_.c_str(); }
  Result<std::uint64_t> get_cap(std::uint64_t cap) override;
  Result<KmsResources> resources() override;
  Result<KmsConnector> connector(std::uint32_t id) override;
  Result<KmsEncoder> encoder(std::uint32_t id) override;
  Result<KmsCrtc> crtc(std::uint32_t id) override;
  Result<DumbBuffer> create_dumb(std::uint32_t width, std::uint32_t height) override;
  Result<std::uint64_t> map_dumb(std::uint32_t handle) override;
  void destroy_dumb(std::uint32_t handle) noexcept override;
  Result<std::uint32_t> add_fb(std::uint32_t width, std::uint32_t height, std::uint32_t pitch,
                               std::uint32_t handle) override;
  void remove_fb(std::uint32_t fb_id) noexcept override;
  Status set_crtc(std::uint32_t crtc_id, std::uint32_t fb_id, std::uint32_t x, std::uint32_t y,
                  const std::uint32_t* connectors, int count, const drmModeModeInfo* mode) override;
  Status page_flip(std::uint32_t crtc_id, std::uint32_t fb_id, std::uint64_t user_data) override;
  Status enable_atomic() override;
  Result<AtomicPipe> atomic_pipe(std::uint32_t crtc_id, std::uint32_t connector_id) override;
  Status atomic_commit(const AtomicPipe& pipe, std::uint32_t fb_id, const drmModeModeInfo* mode,
                       std::uint64_t user_data) override;
  Status attach_writeback(AtomicPipe& pipe) override;
  Status atomic_flip_writeback(const AtomicPipe& pipe, std::uint32_t fb_id, std::uint64_t user_data,
                               std::uint32_t writeback_fb, std::int32_t* out_fence) override;
  Result<int> read_flips(FlipEvent* out, int capacity) override;

 private:
  Sys& sys_;
  UniqueFd fd_;
  std::string path_;
  std::uint32_t mode_blob_ = 0;
};

}  // namespace fabmark::drivers::drm
