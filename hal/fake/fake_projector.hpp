// SPDX-License-Identifier: MIT
// A projector with memory buffers, for unit tests: records what was presented and
// advances a simulated vblank clock at the mode's refresh rate.
#pragma once

#include <vector>

#include "hal/projector.hpp"

namespace fabmark::hal {

class FakeProjector final : public Projector {
 public:
  // paced: wait_vblank() sleeps until the next vblank at the mode's refresh rate
  // (as a display does); otherwise vblanks happen at once.
  explicit FakeProjector(DisplayMode mode, int buffers = 2, bool paced = false);

  [[nodiscard]] DisplayMode mode() const override { return mode_; }
  Result<BackBuffer> acquire() override;
  Status present(const BackBuffer& buffer) override;
  Status wait_vblank(MonoNs deadline_ns) override;
  [[nodiscard]] MonoNs last_vblank_ns() const override { return last_vblank_ns_; }

  [[nodiscard]] int presents() const { return presents_; }
  [[nodiscard]] int front_index() const { return front_; }
  [[nodiscard]] std::span<const std::byte> front_pixels() const;
  void lose_device() { lost_ = true; }

 private:
  DisplayMode mode_;
  int stride_;
  std::vector<std::vector<std::byte>> buffers_;
  int front_ = -1;   // scanned out
  int queued_ = -1;  // flip pending
  int presents_ = 0;
  bool lost_ = false;
  bool paced_ = false;
  MonoNs last_vblank_ns_ = 0;
};

}  // namespace fabmark::hal
