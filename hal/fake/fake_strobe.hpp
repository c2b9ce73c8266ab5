// SPDX-License-Identifier: MIT
// A strobe that records pulses, for unit tests.
#pragma once

#include <cstddef>

#include "hal/strobe.hpp"

namespace fabmark::hal {

class FakeStrobe final : public Strobe {
 public:
  Status arm(const StrobePulse& pulse) override {
    if (pulse.width_ns <= 0) return Status::error(ErrorCode::invalid_argument, "strobe: pulse width must be > 0 ns");
    armed_ = pulse;
    ++arms_;
    last_pulse_ns_ = monotonic_now_ns() + pulse.delay_ns;
    return Status::ok();
  }
  Status fire(const StrobePulse& pulse) override {
    if (pulse.width_ns <= 0) return Status::error(ErrorCode::invalid_argument, "strobe: pulse width must be > 0 ns");
    ++fires_;
    last_pulse_ns_ = monotonic_now_ns();
    return Status::ok();
  }
  [[nodiscard]] MonoNs last_pulse_ns() const override { return last_pulse_ns_; }
  [[nodiscard]] std::size_t arms() const { return arms_; }
  [[nodiscard]] std::size_t fires() const { return fires_; }
  [[nodiscard]] StrobePulse armed() const { return armed_; }

 private:
  StrobePulse armed_{};
  std::size_t arms_ = 0;
  std::size_t fires_ = 0;
  MonoNs last_pulse_ns_ = 0;
};

}  // namespace fabmark::hal
