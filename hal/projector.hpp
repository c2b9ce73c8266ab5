// SPDX-License-Identifier: MIT
// The projector interface: a DRM/KMS output on the appliance, an image the virtual
// rig lights its world with in simulation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "platform/clock.hpp"
#include "platform/status.hpp"

namespace fabmark::hal {

struct DisplayMode {
  int width = 0;
  int height = 0;
  double refresh_hz = 60.0;
};

// A back buffer in XRGB8888 (byte order B, G, R, X in memory, as DRM defines it).
struct BackBuffer {
  std::span<std::byte> pixels;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per line
  int index = -1;  // which of the driver's buffers

  [[nodiscard]] bool valid() const noexcept { return index >= 0 && !pixels.empty(); }
  [[nodiscard]] std::byte* line(int y) const noexcept {
    return pixels.data() + static_cast<std::ptrdiff_t>(y) * stride;
  }
};

class Projector {
 public:
  virtual ~Projector() = default;
  [[nodiscard]] virtual DisplayMode mode() const = 0;
  // A buffer not being scanned out nor queued; ErrorCode::busy if none is free.
  virtual Result<BackBuffer> acquire() = 0;
  // Queues the buffer to be shown at the next vblank (page flip). Returns at once.
  virtual Status present(const BackBuffer& buffer) = 0;
  // Waits until the queued flip completed or the deadline passed.
  virtual Status wait_vblank(MonoNs deadline_ns) = 0;
  [[nodiscard]] virtual MonoNs last_vblank_ns() const = 0;
};

}  // namespace fabmark::hal
