// SPDX-License-Identifier: MIT
// LibgpiodLines: each requested line keeps its own chip handle, so releasing one
// line never closes the chip under another.
#include <gpiod.h>

#include <cerrno>
#include <cstring>

#include "drivers/gpiod/gpio_lines.hpp"
#include "drivers/sys/sys.hpp"

namespace fabmark::drivers::gpiod {

LibgpiodLines::~LibgpiodLines() {
  for (int i = 0; i < kMaxLines; ++i) release(i);
}

Result<int> LibgpiodLines::request_output(const LineSpec& spec, const char* consumer) {
  int slot = -1;
  for (int i = 0; i < kMaxLines && slot < 0; ++i) {
    if (held_[i].chip == nullptr) slot = i;
  }
  if (slot < 0) return Status::error(ErrorCode::out_of_range, "gpiod: more than %d lines requested", kMaxLines);
  const char* chip_name = spec.chip.c_str();
  gpiod_chip* chip = gpiod_chip_open_lookup(chip_name);
  if (chip == nullptr) {
    // A bare name is looked up under /dev; name the node so the hint can stat it.
    const std::string node = std::strchr(chip_name, '/') != nullptr ? chip_name : std::string("/dev/") + chip_name;
    if (errno == EACCES || errno == EBUSY) return open_error(node.c_str(), errno, "gpio");
    return sys_error(chip_name, "gpiod_chip_open_lookup", errno);
  }

  gpiod_line* line = nullptr;
  if (!spec.name.empty()) {
    line = gpiod_chip_find_line(chip, spec.name.c_str());
    if (line == nullptr) {
      const int err = errno;
      gpiod_chip_close(chip);
      // libgpiod v1 reports "no such name" as ENOENT; say which name.
      if (err == ENOENT || err == 0)
        return Status::error(ErrorCode::not_found, "%s: gpiod_chip_find_line: no line named '%s'", chip_name,
                             spec.name.c_str());
      return sys_error(chip_name, "gpiod_chip_find_line", err);
    }
  } else {
    if (spec.offset < 0) {
      gpiod_chip_close(chip);
      return Status::error(ErrorCode::invalid_argument, "%s: a line needs a name or an offset >= 0", chip_name);
    }
    line = gpiod_chip_get_line(chip, static_cast<unsigned>(spec.offset));
    if (line == nullptr) {
      const int err = errno;
      gpiod_chip_close(chip);
      Status s = sys_error(chip_name, "gpiod_chip_get_line", err);
      return s.prefix("offset %d: ", spec.offset);
    }
  }
  gpiod_line_request_config config{};
  config.consumer = consumer;
  config.request_type = GPIOD_LINE_REQUEST_DIRECTION_OUTPUT;
  config.flags = spec.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  const int offset = static_cast<int>(gpiod_line_offset(line));
  if (gpiod_line_request(line, &config, 0) != 0) {
    const int err = errno;
    gpiod_chip_close(chip);
    // EBUSY: another consumer (gpioset, a kernel driver) holds the line.
    Status s = sys_error(chip_name, "gpiod_line_request", err);
    return s.prefix("line %d: ", offset);
  }
  held_[slot] = Held{chip, line, spec.chip, offset};
  return slot;
}

Status LibgpiodLines::set_value(int handle, int value) {
  if (handle < 0 || handle >= kMaxLines || held_[handle].line == nullptr)
    return Status::error(ErrorCode::invalid_argument, "gpiod: line handle %d not requested", handle);
  Held& h = held_[handle];
  if (gpiod_line_set_value(h.line, value) != 0) {
    Status s = sys_error(h.chip_name.c_str(), "gpiod_line_set_value", errno);
    return s.prefix("line %d: ", h.offset);
  }
  return Status::ok();
}

void LibgpiodLines::release(int handle) {
  if (handle < 0 || handle >= kMaxLines || held_[handle].chip == nullptr) return;
  gpiod_line_release(held_[handle].line);
  gpiod_chip_close(held_[handle].chip);
  held_[handle] = Held{};
}

}  // namespace fabmark::drivers::gpiod
