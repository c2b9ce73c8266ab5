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

const char* pixel_format_name(hal::PixelFormat format) noexcept { return hal::fourcc_name(format); }

namespace io {
namespace {

using T = yaml::KeyType;

// The section's keys, once: the readers below take their names and ranges from
// here, and app/rig/README.md's table is this one (RigDevices.TheReadmeTableIsTheSchemas).
constexpr yaml::Key kKeys[] = {
    {"ir_left", T::map, {}, "none", "IR-left's V4L2 capture node, the `<camera>` keys below"},
    {"ir_right", T::map, {}, "none", "IR-right's"},
    {"rgb", T::map, {}, "none", "the RGB camera's; the closed loop needs colour (RGB3, BGR3 or YUYV)"},
    {"strobe", T::map, {}, "none", "the IR illuminator's GPIO line and the cameras' trigger line (libgpiod)"},
    {"projector", T::map, {}, "none", "the projector's DRM/KMS output"},
    {"<camera>/path",
     T::text,
     {},
     "none",
     "a stable node name, `/dev/v4l/by-path/...` or `/dev/v4l/by-id/...`; without it `card` and `bus_info`"},
    {"<camera>/card", T::text, {}, "none", "VIDIOC_QUERYCAP's card name (`v4l2-ctl --all` shows it)"},
    {"<camera>/bus_info", T::text, {}, "none", "VIDIOC_QUERYCAP's bus_info, with `card`"},
    {"<camera>/input", T::integer, {-1, 255}, "-1: the current one", "VIDIOC_S_INPUT before the format"},
    {"<camera>/format",
     T::text,
     {},
     "`GREY`",
     "`GREY`, `Y10`, `Y12`, `Y16`, `YUYV`, `RGB3` (`RGB24`), `BGR3` (`BGR24`)"},
    {"<camera>/width", T::integer, {16, 16384}, "required", "pixels; must equal the camera block's `image_size`"},
    {"<camera>/height", T::integer, {16, 16384}, "required", "pixels"},
    {"<camera>/interval_s", T::number, {1e-4, 10}, "1/60", "frame interval, s (VIDIOC_S_PARM where the camera has it)"},
    {"<camera>/buffers", T::integer, {2, 32}, "4", "mmap buffers"},
    {"<camera>/exposure_us",
     T::integer,
     {1, 10'000'000},
     "the camera's auto exposure",
     "manual exposure, us (auto exposure is switched off)"},
    {"<camera>/gain", T::integer, {0, 1'000'000}, "the driver's", "analogue gain, driver units"},
    {"strobe/chip", T::text, {}, "`gpiochip0`", "gpiochipN, a path, or the chip's label"},
    {"strobe/line", T::text, {}, "none", "the strobe's line name (`gpioinfo` lists them); or `offset`"},
    {"strobe/offset", T::integer, {-1, 65535}, "-1: by `line`", "the strobe's line offset on the chip"},
    {"strobe/active_low", T::flag, {}, "`false`", "`true` for an open-drain driver that lights on low"},
    {"strobe/trigger_line", T::text, {}, "none", "the cameras' trigger line name; or `trigger_offset`"},
    {"strobe/trigger_offset", T::integer, {-1, 65535}, "-1: by `trigger_line`", "the trigger line's offset"},
    {"strobe/trigger_mode",
     T::text,
     {},
     "`external` with a trigger line, else `free_running`",
     "`external`: the trigger starts each exposure; `free_running`: the strobe is lit once per captured pair"},
    {"strobe/width_ms", T::number, {0.001, 20}, "2", "pulse length, ms (20: the LED duty limit, drivers/gpiod)"},
    {"strobe/delay_ms", T::number, {0, 100}, "0", "from the trigger edge to the pulse, ms"},
    {"projector/card", T::text, {}, "`/dev/dri/card0`", "the DRM device"},
    {"projector/connector", T::text, {}, "the first connected one", "the connector's name, e.g. `HDMI-A-1`"},
    {"projector/width",
     T::integer,
     {0, 16384},
     "0: the preferred mode",
     "mode width with `height`; must equal the projector block's `image_size`"},
    {"projector/height", T::integer, {0, 16384}, "0: the preferred mode", "mode height"},
    {"projector/refresh_hz", T::number, {0, 1000}, "0: any at that size", "the mode's refresh rate, Hz"},
    {"projector/buffers", T::integer, {2, 3}, "2", "scan-out buffers: 2 (double) or 3 (triple)"},
    {"projector/atomic", T::flag, {}, "`true`", "`false` forces the legacy SETCRTC + PAGE_FLIP path"},
};

const yaml::Key& key(std::string_view path) { return yaml::key_at(kKeys, path); }

Result<CameraDevice> read_camera(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "<camera>/")));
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
  FABMARK_TRY(f.integer(key("<camera>/width"), c.mode.width, yaml::Need::required));
  FABMARK_TRY(f.integer(key("<camera>/height"), c.mode.height, yaml::Need::required));
  c.mode.frame_interval_s = 1.0 / 60.0;
  FABMARK_TRY(f.number(key("<camera>/interval_s"), c.mode.frame_interval_s));
  FABMARK_TRY(f.integer(key("<camera>/input"), c.input));
  FABMARK_TRY(f.integer(key("<camera>/buffers"), c.buffers));
  if (f.has("exposure_us")) {
    int e = 0;
    FABMARK_TRY(f.integer(key("<camera>/exposure_us"), e));
    c.exposure_us = e;
  }
  if (f.has("gain")) {
    int g = 0;
    FABMARK_TRY(f.integer(key("<camera>/gain"), g));
    c.gain = g;
  }
  return c;
}

Result<StrobeDevice> read_strobe(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "strobe/")));
  StrobeDevice s;
  FABMARK_TRY(f.text("chip", s.chip));
  FABMARK_TRY(f.text("line", s.line));
  FABMARK_TRY(f.integer(key("strobe/offset"), s.offset));
  if (s.line.empty() && s.offset < 0)
    return f.error(ErrorCode::not_found, "line", "missing: the strobe's line name (gpioinfo lists them) or offset");
  FABMARK_TRY(f.flag("active_low", s.active_low));
  FABMARK_TRY(f.text("trigger_line", s.trigger_line));
  FABMARK_TRY(f.integer(key("strobe/trigger_offset"), s.trigger_offset));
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
  FABMARK_TRY(f.number(key("strobe/width_ms"), s.width_ms));
  FABMARK_TRY(f.number(key("strobe/delay_ms"), s.delay_ms));
  return s;
}

Result<ProjectorDevice> read_projector(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "projector/")));
  ProjectorDevice p;
  FABMARK_TRY(f.text("card", p.card));
  FABMARK_TRY(f.text("connector", p.connector));
  FABMARK_TRY(f.integer(key("projector/width"), p.width));
  FABMARK_TRY(f.integer(key("projector/height"), p.height));
  if ((p.width == 0) != (p.height == 0))
    return f.error(ErrorCode::invalid_argument, "width", "give width and height together (or neither: preferred mode)");
  FABMARK_TRY(f.number(key("projector/refresh_hz"), p.refresh_hz));
  FABMARK_TRY(f.integer(key("projector/buffers"), p.buffers));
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
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "")));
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

std::span<const yaml::Key> device_keys() { return kKeys; }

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

std::span<const yaml::Key> rig_devices_keys() { return io::device_keys(); }

}  // namespace fabmark::rig
