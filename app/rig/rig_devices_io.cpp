// SPDX-License-Identifier: MIT
// The `devices:` section (app/rig/README.md documents each key).
#include <strings.h>

#include "app/rig/rig_file_io.hpp"

namespace fabmark::rig {

std::optional<hal::PixelFormat> parse_pixel_format(const std::string& name) noexcept {
  struct Name {
    const char* text;
    hal::PixelFormat format;
  };
  // V4L2's fourcc names (RGB3, BGR3) and the spelled-out ones people write.
  constexpr Name kNames[] = {
      {"GREY", hal::PixelFormat::grey},   {"Y10", hal::PixelFormat::y10},    {"Y12", hal::PixelFormat::y12},
      {"Y16", hal::PixelFormat::y16},     {"YUYV", hal::PixelFormat::yuyv},  {"RGB3", hal::PixelFormat::rgb24},
      {"RGB24", hal::PixelFormat::rgb24}, {"BGR3", hal::PixelFormat::bgr24}, {"BGR24", hal::PixelFormat::bgr24}};
  for (const auto& n : kNames)
    if (strcasecmp(name.c_str(), n.text) == 0) return n.format;
  return std::nullopt;
}

const char* pixel_format_name(hal::PixelFormat format) noexcept {
  switch (format) {
    case hal::PixelFormat::grey: return "GREY";
    case hal::PixelFormat::y10: return "Y10";
    case hal::PixelFormat::y12: return "Y12";
    case hal::PixelFormat::y16: return "Y16";
    case hal::PixelFormat::yuyv: return "YUYV";
    case hal::PixelFormat::rgb24: return "RGB3";
    case hal::PixelFormat::bgr24: return "BGR3";
  }
  return "?";
}

namespace io {
namespace {

Result<CameraDevice> read_camera(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys({"path", "card", "bus_info", "input", "format", "width", "height", "interval_s", "buffers",
                           "exposure_us", "gain"}));
  CameraDevice c;
  FABMARK_TRY(f.text("path", c.path));
  FABMARK_TRY(f.text("card", c.card));
  FABMARK_TRY(f.text("bus_info", c.bus_info));
  if (c.path.empty() && (c.card.empty() || c.bus_info.empty())) {
    return f.error(ErrorCode::not_found, "path",
                   "missing: name the camera by path (/dev/v4l/by-path/... or /dev/v4l/by-id/...) or by card and "
                   "bus_info (v4l2-ctl --all shows both)");
  }
  std::string format = "GREY";
  FABMARK_TRY(f.text("format", format));
  const auto pf = parse_pixel_format(format);
  if (!pf)
    return f.error(ErrorCode::unsupported, "format", "'%s': expected GREY, Y10, Y12, Y16, YUYV, RGB3 or BGR3",
                   format.c_str());
  c.mode.format = *pf;
  c.mode.width = 640;
  c.mode.height = 480;
  FABMARK_TRY(f.integer("width", 16, 16384, c.mode.width, yaml::Need::required));
  FABMARK_TRY(f.integer("height", 16, 16384, c.mode.height, yaml::Need::required));
  c.mode.frame_interval_s = 1.0 / 60.0;
  FABMARK_TRY(f.number("interval_s", 1e-4, 10, c.mode.frame_interval_s));
  FABMARK_TRY(f.integer("input", -1, 255, c.input));
  FABMARK_TRY(f.integer("buffers", 2, 32, c.buffers));
  if (f.has("exposure_us")) {
    int e = 0;
    FABMARK_TRY(f.integer("exposure_us", 1, 10'000'000, e));
    c.exposure_us = e;
  }
  if (f.has("gain")) {
    int g = 0;
    FABMARK_TRY(f.integer("gain", 0, 1'000'000, g));
    c.gain = g;
  }
  return c;
}

Result<StrobeDevice> read_strobe(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys({"chip", "line", "offset", "active_low", "trigger_line", "trigger_offset", "trigger_mode",
                           "width_ms", "delay_ms"}));
  StrobeDevice s;
  FABMARK_TRY(f.text("chip", s.chip));
  FABMARK_TRY(f.text("line", s.line));
  FABMARK_TRY(f.integer("offset", -1, 65535, s.offset));
  if (s.line.empty() && s.offset < 0)
    return f.error(ErrorCode::not_found, "line", "missing: the strobe's line name (gpioinfo lists them) or offset");
  FABMARK_TRY(f.flag("active_low", s.active_low));
  FABMARK_TRY(f.text("trigger_line", s.trigger_line));
  FABMARK_TRY(f.integer("trigger_offset", -1, 65535, s.trigger_offset));
  std::string mode = s.trigger_line.empty() && s.trigger_offset < 0 ? "free_running" : "external";
  FABMARK_TRY(f.text("trigger_mode", mode));
  if (mode == "free_running") {
    s.trigger_mode = TriggerMode::free_running;
  } else if (mode == "external") {
    s.trigger_mode = TriggerMode::external;
    if (s.trigger_line.empty() && s.trigger_offset < 0)
      return f.error(ErrorCode::invalid_argument, "trigger_mode", "external needs trigger_line or trigger_offset");
  } else {
    return f.error(ErrorCode::invalid_argument, "trigger_mode", "'%s': expected free_running or external",
                   mode.c_str());
  }
  // 20 ms is the driver's LED duty limit (drivers/gpiod/gpiod_strobe.hpp).
  FABMARK_TRY(f.number("width_ms", 0.001, 20, s.width_ms));
  FABMARK_TRY(f.number("delay_ms", 0, 100, s.delay_ms));
  return s;
}

Result<ProjectorDevice> read_projector(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys({"card", "connector", "width", "height", "refresh_hz", "buffers", "atomic"}));
  ProjectorDevice p;
  FABMARK_TRY(f.text("card", p.card));
  FABMARK_TRY(f.text("connector", p.connector));
  FABMARK_TRY(f.integer("width", 0, 16384, p.width));
  FABMARK_TRY(f.integer("height", 0, 16384, p.height));
  if ((p.width == 0) != (p.height == 0))
    return f.error(ErrorCode::invalid_argument, "width", "give width and height together (or neither: preferred mode)");
  FABMARK_TRY(f.number("refresh_hz", 0, 1000, p.refresh_hz));
  FABMARK_TRY(f.integer("buffers", 2, 3, p.buffers));
  FABMARK_TRY(f.flag("atomic", p.atomic));
  return p;
}

void write_camera(cv::FileStorage& fs, const char* key, const CameraDevice& c) {
  fs << key << "{";
  if (!c.path.empty()) fs << "path" << c.path;
  if (!c.card.empty()) fs << "card" << c.card;
  if (!c.bus_info.empty()) fs << "bus_info" << c.bus_info;
  fs << "format" << pixel_format_name(c.mode.format) << "width" << c.mode.width << "height" << c.mode.height
     << "interval_s" << c.mode.frame_interval_s << "buffers" << c.buffers;
  if (c.input >= 0) fs << "input" << c.input;
  if (c.exposure_us) fs << "exposure_us" << *c.exposure_us;
  if (c.gain) fs << "gain" << *c.gain;
  fs << "}";
}

}  // namespace

Status read_devices(const yaml::Fields& f, RigDevices& out) {
  FABMARK_TRY(f.only_keys({"ir_left", "ir_right", "rgb", "strobe", "projector"}));
  for (auto [key, slot] : {std::pair{"ir_left", &out.ir_left}, {"ir_right", &out.ir_right}, {"rgb", &out.rgb}}) {
    if (!f.has(key)) continue;
    auto c = read_camera(f.child(key));
    if (!c) return c.status();
    *slot = std::move(*c);
  }
  if (f.has("strobe")) {
    auto s = read_strobe(f.child("strobe"));
    if (!s) return s.status();
    out.strobe = std::move(*s);
  }
  if (f.has("projector")) {
    auto p = read_projector(f.child("projector"));
    if (!p) return p.status();
    out.projector = std::move(*p);
  }
  return Status::ok();
}

void write_devices(cv::FileStorage& fs, const RigDevices& d) {
  fs << "devices"
     << "{";
  if (d.ir_left) write_camera(fs, "ir_left", *d.ir_left);
  if (d.ir_right) write_camera(fs, "ir_right", *d.ir_right);
  if (d.rgb) write_camera(fs, "rgb", *d.rgb);
  if (d.strobe) {
    const auto& s = *d.strobe;
    fs << "strobe"
       << "{"
       << "chip" << s.chip;
    if (!s.line.empty()) fs << "line" << s.line;
    if (s.offset >= 0) fs << "offset" << s.offset;
    fs << "active_low" << (s.active_low ? 1 : 0);
    if (!s.trigger_line.empty()) fs << "trigger_line" << s.trigger_line;
    if (s.trigger_offset >= 0) fs << "trigger_offset" << s.trigger_offset;
    fs << "trigger_mode" << (s.trigger_mode == TriggerMode::external ? "external" : "free_running") << "width_ms"
       << s.width_ms << "delay_ms" << s.delay_ms << "}";
  }
  if (d.projector) {
    const auto& p = *d.projector;
    fs << "projector"
       << "{"
       << "card" << p.card;
    if (!p.connector.empty()) fs << "connector" << p.connector;
    fs << "width" << p.width << "height" << p.height << "refresh_hz" << p.refresh_hz << "buffers" << p.buffers
       << "atomic" << (p.atomic ? 1 : 0) << "}";
  }
  fs << "}";
}

}  // namespace io
}  // namespace fabmark::rig
