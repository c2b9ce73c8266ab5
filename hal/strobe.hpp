// SPDX-License-Identifier: MIT
// The IR illuminator / camera trigger interface (a GPIO line on real hardware).
#pragma once

#include "platform/clock.hpp"
#include "platform/status.hpp"

namespace fabmark::hal {

struct StrobePulse {
  MonoNs width_ns = 2'000'000;  // how long the illuminator is lit
  MonoNs delay_ns = 0;          // from the exposure trigger to the pulse's rising edge
};

class Strobe {
 public:
  virtual ~Strobe() = default;
  // The next exposure is lit with this pulse (cameras and strobe share a trigger).
  virtual Status arm(const StrobePulse& pulse) = 0;
  // Fires one pulse now, outside any exposure (bench and alignment use).
  virtual Status fire(const StrobePulse& pulse) = 0;
  // When the last pulse's rising edge happened, CLOCK_MONOTONIC.
  [[nodiscard]] virtual MonoNs last_pulse_ns() const = 0;
};

}  // namespace fabmark::hal
