// SPDX-License-Identifier: MIT
#include "drivers/gpiod/gpiod_strobe.hpp"

#include <algorithm>
#include <array>

namespace fabmark::drivers::gpiod {

GpiodStrobe::GpiodStrobe(Sys& sys, GpioLines& lines, GpiodStrobeConfig config)
    : sys_(sys), lines_(lines), config_(std::move(config)) {}

GpiodStrobe::~GpiodStrobe() {
  // Leave the illuminator dark: a line left high would overheat the LEDs.
  if (strobe_ >= 0) {
    static_cast<void>(lines_.set_value(strobe_, 0));
    lines_.release(strobe_);
  }
  if (trigger_ >= 0) {
    static_cast<void>(lines_.set_value(trigger_, 0));
    lines_.release(trigger_);
  }
}

Result<std::unique_ptr<GpiodStrobe>> GpiodStrobe::open(Sys& sys, GpioLines& lines, const GpiodStrobeConfig& config) {
  std::unique_ptr<GpiodStrobe> s(new GpiodStrobe(sys, lines, config));
  auto strobe = lines.request_output(config.strobe, config.consumer.c_str());
  if (!strobe) return strobe.status();
  s->strobe_ = *strobe;
  if (config.trigger) {
    auto trigger = lines.request_output(*config.trigger, config.consumer.c_str());
    if (!trigger) return trigger.status();
    s->trigger_ = *trigger;
  }
  return s;
}

Status GpiodStrobe::check(const hal::StrobePulse& pulse) const {
  if (pulse.width_ns <= 0 || pulse.width_ns > config_.max_pulse_ns || pulse.delay_ns < 0)
    return Status::error(ErrorCode::out_of_range, "strobe %s: pulse width %.3f ms (limit %.3f ms), delay %.3f ms",
                         config_.strobe.chip.c_str(), ns_to_ms(pulse.width_ns), ns_to_ms(config_.max_pulse_ns),
                         ns_to_ms(pulse.delay_ns));
  return Status::ok();
}

Status GpiodStrobe::pulse(const hal::StrobePulse& p, bool with_trigger) {
  FABMARK_TRY(check(p));
  struct Edge {
    MonoNs at;
    int line;
    int value;
  };
  const MonoNs t0 = sys_.now_ns();
  std::array<Edge, 4> edges{};
  int n = 0;
  edges[n++] = {t0 + p.delay_ns, strobe_, 1};
  edges[n++] = {t0 + p.delay_ns + p.width_ns, strobe_, 0};
  if (with_trigger) {
    edges[n++] = {t0, trigger_, 1};
    edges[n++] = {t0 + config_.trigger_width_ns, trigger_, 0};
  }
  // Ties keep falling edges after rising ones of the same instant by list order.
  // Insertion sort, stable, in place: std::stable_sort takes a heap buffer at
  // every call, and arm() runs once a frame.
  const auto count = static_cast<std::size_t>(n);
  for (std::size_t i = 1; i < count; ++i) {
    const Edge e = edges[i];
    std::size_t j = i;
    for (; j > 0 && edges[j - 1].at > e.at; --j) edges[j] = edges[j - 1];
    edges[j] = e;
  }
  Status failed;
  for (int i = 0; i < n; ++i) {
    sys_.sleep_until_ns(edges[i].at);
    Status s = lines_.set_value(edges[i].line, edges[i].value);
    const MonoNs when = sys_.now_ns();
    if (!s && failed.is_ok()) failed = s;
    if (s && edges[i].value == 1) (edges[i].line == strobe_ ? last_pulse_ns_ : last_trigger_ns_) = when;
  }
  if (!failed.is_ok()) {
    // Whatever went wrong mid-pulse, try to leave both lines low.
    static_cast<void>(lines_.set_value(strobe_, 0));
    if (with_trigger) static_cast<void>(lines_.set_value(trigger_, 0));
  }
  return failed;
}

Status GpiodStrobe::arm(const hal::StrobePulse& p) { return pulse(p, trigger_ >= 0); }

Status GpiodStrobe::fire(const hal::StrobePulse& p) { return pulse(p, false); }

}  // namespace fabmark::drivers::gpiod
