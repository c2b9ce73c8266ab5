// SPDX-License-Identifier: MIT
// GPIO output lines: what the strobe needs from libgpiod (v1 API), behind an
// interface so unit tests can record edges instead of toggling pins.
#pragma once

#include <array>
#include <string>

#include "platform/status.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace fabmark::drivers::gpiod {

// A line by chip and either name or offset. `chip` is anything libgpiod's
// gpiod_chip_open_lookup() takes: "gpiochip0", "/dev/gpiochip0", a chip label
// ("gpio-sim.0-node0") or a number.
struct LineSpec {
  std::string chip;
  std::string name;  // the line's name in the device tree / gpio-sim; wins over offset
  int offset = -1;
  bool active_low = false;  // value 1 drives the pin low (an open-drain LED driver)
};

class GpioLines {
 public:
  virtual ~GpioLines() = default;
  // Requests `spec` as an output driven to logical 0; returns a handle.
  virtual Result<int> request_output(const LineSpec& spec, const char* consumer) = 0;
  // Logical value (active-low already applied by the kernel).
  virtual Status set_value(int handle, int value) = 0;
  virtual void release(int handle) = 0;
};

// libgpiod v1 (the character device; sysfs GPIO is deprecated).
class LibgpiodLines final : public GpioLines {
 public:
  static constexpr int kMaxLines = 4;
  LibgpiodLines() = default;
  ~LibgpiodLines() override;
  LibgpiodLines(const LibgpiodLines&) = delete;
  LibgpiodLines& operator=(const LibgpiodLines&) = delete;

  Result<int> request_output(const LineSpec& spec, const char* consumer) override;
  Status set_value(int handle, int value) override;
  void release(int handle) override;

 private:
  struct Held {
    gpiod_chip* chip = nullptr;
    gpiod_line* line = nullptr;
    std::string chip_name;
    int offset = -1;
  };
  std::array<Held, kMaxLines> held_{};
};

}  // namespace fabmark::drivers::gpiod
