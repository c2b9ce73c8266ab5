// SPDX-License-Identifier: MIT
// The IR strobe on GPIO lines: an illuminator line and, optionally, a camera
// trigger line. arm() starts an exposure (trigger edge) and lights it: the
// strobe rises `delay` after the trigger and stays up for `width`. Timing comes
// from absolute CLOCK_MONOTONIC sleeps, so edges do not drift with call latency.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "drivers/gpiod/gpio_lines.hpp"
#include "drivers/sys/sys.hpp"
#include "hal/strobe.hpp"

namespace fabmark::drivers::gpiod {

struct GpiodStrobeConfig {
  LineSpec strobe;
  std::optional<LineSpec> trigger;  // cameras in external-trigger mode start exposure on its rising edge
  std::string consumer = "fabmark";
  MonoNs trigger_width_ns = 100'000;  // camera triggers want a pulse, not a level
  MonoNs max_pulse_ns = 20'000'000;   // LED duty limit: a longer pulse is a bug
};

class GpiodStrobe final : public hal::Strobe {
 public:
  static Result<std::unique_ptr<GpiodStrobe>> open(Sys& sys, GpioLines& lines, const GpiodStrobeConfig& config);
  ~GpiodStrobe() override;
  GpiodStrobe(const GpiodStrobe&) = delete;
  GpiodStrobe& operator=(const GpiodStrobe&) = delete;

  // Blocks for delay + width (a few ms); call it from the thread that paces exposures.
  Status arm(const hal::StrobePulse& pulse) override;
  Status fire(const hal::StrobePulse& pulse) override;
  [[nodiscard]] MonoNs last_pulse_ns() const override { return last_pulse_ns_; }
  // When the last trigger edge went out (the exposure start the strobe aligns with).
  [[nodiscard]] MonoNs last_trigger_ns() const { return last_trigger_ns_; }
  [[nodiscard]] bool has_trigger() const { return trigger_ >= 0; }

 private:
  GpiodStrobe(Sys& sys, GpioLines& lines, GpiodStrobeConfig config);
  Status pulse(const hal::StrobePulse& pulse, bool with_trigger);
  Status check(const hal::StrobePulse& pulse) const;

  Sys& sys_;
  GpioLines& lines_;
  GpiodStrobeConfig config_;
  int strobe_ = -1;
  int trigger_ = -1;
  MonoNs last_pulse_ns_ = 0;
  MonoNs last_trigger_ns_ = 0;
};

}  // namespace fabmark::drivers::gpiod
