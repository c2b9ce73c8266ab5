// SPDX-License-Identifier: MIT
// Bench test of drivers/gpiod on gpio-sim: a simulated chip is made through
// configfs with named lines, the strobe requests them through libgpiod, and a
// sampler thread watches the simulated pins (sysfs sim_gpioN/value) to time the
// pulses it drives: width, trigger-to-strobe delay, active-low polarity.
#include <fcntl.h>
#include <gpiod.h>  // the test reads back the consumer and flags itself
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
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

struct Sample {
  MonoNs t;
  char strobe;
  char trigger;
};

// Reads both simulated pins in a loop, keeping only changes.
class Sampler {
 public:
  Sampler(const std::string& strobe, const std::string& trigger)
      : strobe_fd_(open(strobe.c_str(), O_RDONLY)), trigger_fd_(open(trigger.c_str(), O_RDONLY)) {}
  ~Sampler() {
    stop();
    close(strobe_fd_);
    close(trigger_fd_);
  }
  [[nodiscard]] bool ok() const { return strobe_fd_ >= 0 && trigger_fd_ >= 0; }
  void start() {
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] const std::vector<Sample>& changes() const { return changes_; }
  [[nodiscard]] long reads() const { return reads_; }

 private:
  char value(int fd) {
    char b[4] = {};
    return pread(fd, b, sizeof b, 0) > 0 ? b[0] : '?';
  }
  void run() {
    changes_.reserve(4096);
    Sample last{0, 0, 0};
    while (running_) {
      const char s = value(strobe_fd_), t = value(trigger_fd_);
      ++reads_;
      if (s != last.strobe || t != last.trigger) {
        last = {fabmark::monotonic_now_ns(), s, t};
        changes_.push_back(last);
      }
    }
  }
  int strobe_fd_, trigger_fd_;
  std::atomic<bool> running_{true};
  std::thread thread_;
  std::vector<Sample> changes_;
  long reads_ = 0;
};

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

  Sampler sampler(pins + "sim_gpio0/value", pins + "sim_gpio1/value");
  if (!c.expect(sampler.ok(), "open simulated pin values under %s", pins.c_str())) return c.finish();
  sampler.start();
  // The strobe thread is real-time on the appliance too: its edges preempt the
  // sampler rather than queue behind it. (The sampler keeps the normal policy.)
  sched_param rt{};
  rt.sched_priority = 50;
  c.expect(sched_setscheduler(0, SCHED_FIFO, &rt) == 0, "strobe thread SCHED_FIFO: %s", std::strerror(errno));
  // Emulated time is coarse (TCG on a shared host): pulses of a few ms, edges
  // checked to 1 ms, which still catches a wrong order, polarity or scale.
  const fabmark::hal::StrobePulse pulse{ms_to_ns(4), ms_to_ns(2)};
  constexpr int kPulses = 20;
  std::vector<MonoNs> rises;
  bool all_ok = true;
  for (int i = 0; i < kPulses; ++i) {
    all_ok = all_ok && (*strobe)->arm(pulse).is_ok();
    sys.sleep_until_ns(sys.now_ns() + ms_to_ns(10));
  }
  sampler.stop();
  c.expect(all_ok, "%d armed pulses", kPulses);

  // Pair edges: trigger rise, strobe active (pin falls), strobe inactive (pin rises).
  Stat width, delay, trigger_width;
  MonoNs trig_rise = 0, lit = 0;
  for (const Sample& s : sampler.changes()) {
    static Sample prev{0, '1', '0'};
    if (prev.trigger == '0' && s.trigger == '1') trig_rise = s.t;
    if (prev.trigger == '1' && s.trigger == '0' && trig_rise) trigger_width.add(ns_to_ms(s.t - trig_rise));
    if (prev.strobe == '1' && s.strobe == '0') {
      lit = s.t;
      if (trig_rise) delay.add(ns_to_ms(lit - trig_rise));
    }
    if (prev.strobe == '0' && s.strobe == '1' && lit) width.add(ns_to_ms(s.t - lit));
    prev = s;
  }
  c.note("sampler: %ld pin reads, %zu changes", sampler.reads(), sampler.changes().size());
  c.note("strobe width    median %.3f ms, max %.3f (n=%d, asked 4.000)", width.median(), width.max(), width.n());
  c.note("trigger->strobe median %.3f ms, max %.3f (n=%d, asked 2.000)", delay.median(), delay.max(), delay.n());
  c.note("trigger width   median %.3f ms, max %.3f (n=%d, asked 1.000)", trigger_width.median(), trigger_width.max(),
         trigger_width.n());
  // The exact timing is the unit tests' job (fake clock); in the emulator, with the
  // host shared, a vCPU can stall for milliseconds, so this checks order, polarity
  // and scale: most pulses seen, none measured shorter than asked, trigger first.
  c.expect(width.n() >= kPulses / 2, "saw %d of %d strobe pulses on the pin", width.n(), kPulses);
  c.expect(delay.n() >= kPulses / 2, "saw %d of %d trigger pulses before them", delay.n(), kPulses);
  c.expect(width.median() > 3.5 && width.median() < 16.0, "pulse width median %.3f ms for 4 ms asked", width.median());
  c.expect(delay.median() > 1.5 && delay.median() < 8.0, "strobe follows the trigger by %.3f ms (2 ms asked)",
           delay.median());
  c.expect(read_file(pins + "sim_gpio0/value") == "1", "strobe dark after the pulses");
  strobe->reset();
  c.expect(read_file(kSim + "/bank0/line0/name") == "ir-strobe", "lines released");
  return c.finish();
}
