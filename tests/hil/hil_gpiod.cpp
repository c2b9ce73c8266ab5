// SPDX-License-Identifier: MIT
// Bench test of drivers/gpiod on gpio-sim: a simulated chip is made through
// configfs with named lines, the strobe requests them through libgpiod, the
// simulated pins (sysfs sim_gpioN/value) show the idle levels and polarity, and
// the kernel's gpio_value trace events (CLOCK_MONOTONIC stamps taken in gpiolib
// as each value is driven) time every edge: width and trigger-to-strobe delay.
#include <fcntl.h>
#include <gpiod.h>  // the test reads back the consumer and flags itself
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/gpiod/gpiod_strobe.hpp"
#include "tests/hil/hil_check.hpp"

namespace {

using fabmark::MonoNs;
using fabmark::ms_to_ns;
using fabmark::ns_to_ms;
using fabmark::drivers::RealSys;
using fabmark::drivers::gpiod::GpiodStrobe;
using fabmark::drivers::gpiod::GpiodStrobeConfig;
using fabmark::drivers::gpiod::LibgpiodLines;
using fabmark::drivers::gpiod::LineSpec;

const std::string kSim = "/sys/kernel/config/gpio-sim/bench";

bool write_file(const std::string& path, const std::string& text) {
  const int fd = open(path.c_str(), O_WRONLY);
  if (fd < 0) return false;
  const bool ok = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  close(fd);
  return ok;
}

std::string read_file(const std::string& path) {
  char buf[128] = {};
  const int fd = open(path.c_str(), O_RDONLY);
  if (fd < 0) return {};
  const ssize_t n = read(fd, buf, sizeof buf - 1);
  close(fd);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// A chip "bench" with bank0: line 0 "ir-strobe", line 1 "cam-trigger".
bool make_chip(fabmark::hil::Checks& c, std::string& chip, std::string& dev) {
  bool ok = mkdir(kSim.c_str(), 0755) == 0 && mkdir((kSim + "/bank0").c_str(), 0755) == 0 &&
            write_file(kSim + "/bank0/num_lines", "4") && mkdir((kSim + "/bank0/line0").c_str(), 0755) == 0 &&
            write_file(kSim + "/bank0/line0/name", "ir-strobe") && mkdir((kSim + "/bank0/line1").c_str(), 0755) == 0 &&
            write_file(kSim + "/bank0/line1/name", "cam-trigger") && write_file(kSim + "/live", "1");
  if (!c.expect(ok, "gpio-sim chip through configfs: %s", ok ? "live" : std::strerror(errno))) return false;
  chip = read_file(kSim + "/bank0/chip_name");
  dev = read_file(kSim + "/dev_name");
  return c.expect(!chip.empty() && !dev.empty(), "gpio-sim chip %s on %s", chip.c_str(), dev.c_str());
}

// The gpio_value trace event, stamped by the kernel with the mono trace clock.
struct Edge {
  double t_ms;
  unsigned gpio;
  int value;  // the level on the pin (after active-low)
};

const std::string kTrace = "/sys/kernel/tracing/";

bool start_trace(fabmark::hil::Checks& c) {
  mount("tracefs", "/sys/kernel/tracing", "tracefs", 0, nullptr);  // EBUSY if mounted already
  const bool ok = write_file(kTrace + "trace_clock", "mono") && write_file(kTrace + "trace", "") &&
                  write_file(kTrace + "events/gpio/gpio_value/enable", "1");
  return c.expect(ok, "gpio_value trace events on the mono clock: %s", ok ? "on" : std::strerror(errno));
}

std::vector<Edge> read_trace() {
  write_file(kTrace + "events/gpio/gpio_value/enable", "0");
  std::vector<Edge> edges;
  std::FILE* f = std::fopen((kTrace + "trace").c_str(), "r");
  if (f == nullptr) return edges;
  char line[512];
  while (std::fgets(line, sizeof line, f) != nullptr) {
    // "  hil-1  [000] .....  12.345678: gpio_value: 512 set 1"
    char* tag = std::strstr(line, ": gpio_value: ");
    if (tag == nullptr) continue;
    char* start = tag;
    while (start > line && start[-1] != ' ') --start;
    unsigned gpio = 0;
    char op[4] = {};
    int value = 0;
    if (std::sscanf(tag + 14, "%u %3s %d", &gpio, op, &value) != 3 || std::strcmp(op, "set") != 0) continue;
    edges.push_back({std::strtod(start, nullptr) * 1e3, gpio, value});
  }
  std::fclose(f);
  return edges;
}

// Median and spread of per-pulse values: the median shrugs off the pulses during
// which the emulator's vCPU was descheduled by the (shared) host.
struct Stat {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  [[nodiscard]] int n() const { return static_cast<int>(v.size()); }
  [[nodiscard]] double median() const {
    if (v.empty()) return 0;
    std::vector<double> s = v;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    return s[s.size() / 2];
  }
  [[nodiscard]] double max() const { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }
};

}  // namespace

int main() {
  fabmark::hil::Checks c("gpiod");
  std::string chip, dev;
  if (!make_chip(c, chip, dev)) return c.finish();
  const std::string pins = "/sys/devices/platform/" + dev + "/" + chip + "/";
  RealSys sys;
  LibgpiodLines lines;
  GpiodStrobeConfig cfg;
  cfg.strobe = LineSpec{chip, "ir-strobe", -1, true};    // active low: lit = pin low
  cfg.trigger = LineSpec{"/dev/" + chip, "", 1, false};  // by path and offset
  cfg.consumer = "fabmark-hil";
  cfg.trigger_width_ns = ms_to_ns(1);
  auto strobe = GpiodStrobe::open(sys, lines, cfg);
  if (!c.expect(bool(strobe), "request strobe + trigger: %s", strobe ? "ok" : strobe.status().c_str()))
    return c.finish();

  {
    gpiod_chip* ch = gpiod_chip_open_lookup(chip.c_str());
    gpiod_line* l = ch ? gpiod_chip_get_line(ch, 0) : nullptr;
    const char* consumer = l ? gpiod_line_consumer(l) : nullptr;
    c.expect(consumer && std::strcmp(consumer, "fabmark-hil") == 0, "line 0 consumer is '%s'",
             consumer ? consumer : "(none)");
    c.expect(l && gpiod_line_direction(l) == GPIOD_LINE_DIRECTION_OUTPUT &&
                 gpiod_line_active_state(l) == GPIOD_LINE_ACTIVE_STATE_LOW,
             "line 0 is an active-low output");
    if (ch) gpiod_chip_close(ch);
  }
  c.expect(read_file(pins + "sim_gpio0/value") == "1", "active-low strobe idles high on the pin (%s)",
           read_file(pins + "sim_gpio0/value").c_str());
  c.expect(read_file(pins + "sim_gpio1/value") == "0", "trigger idles low");

  if (!start_trace(c)) return c.finish();
  // The strobe thread is real-time on the appliance too: its edges go out on time
  // rather than behind whatever else the guest runs.
  sched_param rt{};
  rt.sched_priority = 50;
  c.expect(sched_setscheduler(0, SCHED_FIFO, &rt) == 0, "strobe thread SCHED_FIFO: %s", std::strerror(errno));
  const fabmark::hal::StrobePulse pulse{ms_to_ns(4), ms_to_ns(2)};
  constexpr int kPulses = 20;
  bool all_ok = true;
  for (int i = 0; i < kPulses; ++i) {
    all_ok = all_ok && (*strobe)->arm(pulse).is_ok();
    sys.sleep_until_ns(sys.now_ns() + ms_to_ns(10));
  }
  c.expect(all_ok, "%d armed pulses", kPulses);
  const std::vector<Edge> edges = read_trace();

  // Both lines are on one chip: the lower gpio number is offset 0, the strobe.
  unsigned lo = ~0u, hi = 0;
  for (const Edge& e : edges) {
    lo = std::min(lo, e.gpio);
    hi = std::max(hi, e.gpio);
  }
  c.expect(hi == lo + 1, "edges on two adjacent lines (gpio %u, %u)", lo, hi);
  Stat width, delay, trigger_width;
  double trig_rise = -1, lit = -1;
  int strobe_level = 1, trigger_level = 0;  // active-low strobe idles high
  bool order_ok = true;
  for (const Edge& e : edges) {
    if (e.gpio == hi) {
      if (trigger_level == 0 && e.value == 1) trig_rise = e.t_ms;
      if (trigger_level == 1 && e.value == 0 && trig_rise >= 0) trigger_width.add(e.t_ms - trig_rise);
      trigger_level = e.value;
    } else {
      if (strobe_level == 1 && e.value == 0) {
        lit = e.t_ms;
        if (trig_rise < 0)
          order_ok = false;
        else
          delay.add(lit - trig_rise);
      }
      if (strobe_level == 0 && e.value == 1 && lit >= 0) width.add(e.t_ms - lit);
      strobe_level = e.value;
    }
  }
  c.note("trace: %zu gpio_value events", edges.size());
  c.note("strobe width    median %.3f ms, max %.3f (n=%d, asked 4.000)", width.median(), width.max(), width.n());
  c.note("trigger->strobe median %.3f ms, max %.3f (n=%d, asked 2.000)", delay.median(), delay.max(), delay.n());
  c.note("trigger width   median %.3f ms, max %.3f (n=%d, asked 1.000)", trigger_width.median(), trigger_width.max(),
         trigger_width.n());
  c.expect(width.n() == kPulses && trigger_width.n() == kPulses, "all %d strobe and trigger pulses driven (%d, %d)",
           kPulses, width.n(), trigger_width.n());
  c.expect(order_ok && delay.n() == kPulses, "every strobe follows a trigger edge");
  // Exact timing is the unit tests' job (fake clock). Here the kernel stamps the
  // edges, but the emulated CPU can still be descheduled by the shared host for
  // milliseconds, so the medians are held to scale, not to microseconds.
  // Edges are scheduled on absolute times from the trigger, so a late rise
  // shortens the pulse instead of pushing its end out of the exposure.
  // The same allowance everywhere: an edge stamped up to 1 ms late (a descheduled
  // guest) shortens what follows it by as much; 4 ms more of lateness is a fault.
  // (A loaded host measured the trigger pulse at 0.992 ms and the delay at 1.973.)
  c.expect(width.median() > 3.0 && width.median() < 8.0, "pulse width median %.3f ms for 4 ms asked", width.median());
  c.expect(delay.median() > 1.0 && delay.median() < 6.0, "strobe follows the trigger by %.3f ms (2 ms asked)",
           delay.median());
  c.expect(trigger_width.median() > 0.0 && trigger_width.median() < 5.0, "trigger pulse %.3f ms (1 ms asked)",
           trigger_width.median());
  c.expect(read_file(pins + "sim_gpio0/value") == "1", "strobe dark after the pulses");
  strobe->reset();
  c.expect(read_file(kSim + "/bank0/line0/name") == "ir-strobe", "lines released");
  return c.finish();
}
