// SPDX-License-Identifier: MIT
#include "app/cli/hardware_rig.hpp"

#include <cstdio>

#include "drivers/drm/kms_device.hpp"
#include "drivers/v4l2/v4l2_discovery.hpp"

namespace fabmark::cli {
namespace {

const char* format_name(hal::PixelFormat f) { return rig::pixel_format_name(f); }

drivers::v4l2::V4l2Config camera_config(const rig::CameraDevice& c, const std::string& path) {
  drivers::v4l2::V4l2Config cfg;
  cfg.path = path;
  cfg.input = c.input;
  cfg.mode = c.mode;
  cfg.buffer_count = c.buffers;
  cfg.exposure_us = c.exposure_us;
  cfg.gain = c.gain;
  return cfg;
}

}  // namespace

struct HardwareRig::RealKernel {
  drivers::RealSys sys;
  drivers::gpiod::LibgpiodLines lines;
  drivers::drm::LibdrmDevice kms{sys};
};

Result<std::unique_ptr<HardwareRig>> HardwareRig::open(const rig::RigDevices& d, const std::string& file,
                                                       const HardwareRigNeeds& needs, drivers::Sys& sys,
                                                       drivers::gpiod::GpioLines& lines, drivers::drm::KmsDevice& kms) {
  std::unique_ptr<HardwareRig> r(new HardwareRig());
  const auto missing = [&](const char* key, const char* what) {
    return Status::error(ErrorCode::not_found, "%s: devices/%s: missing; the appliance needs %s (app/rig/README.md)",
                         file.c_str(), key, what);
  };
  struct CameraSlot {
    const char* key;
    const std::optional<rig::CameraDevice>* device;
    std::unique_ptr<drivers::v4l2::V4l2Camera>* camera;
    bool needed;
  };
  const CameraSlot cameras[] = {{"ir_left", &d.ir_left, &r->ir_left_, needs.ir_pair},
                                {"ir_right", &d.ir_right, &r->ir_right_, needs.ir_pair},
                                {"rgb", &d.rgb, &r->rgb_, needs.rgb}};
  for (const CameraSlot& slot : cameras) {
    if (!*slot.device) {
      if (slot.needed)
        return missing(slot.key, slot.key[0] == 'r' ? "the RGB camera for the closed loop" : "both IR cameras");
      continue;
    }
    const rig::CameraDevice& c = **slot.device;
    std::string path = c.path;
    if (path.empty()) {
      auto found = drivers::v4l2::find_capture_node(sys, c.card, c.bus_info);
      if (!found) return Status(found.status()).prefix("%s: devices/%s: ", file.c_str(), slot.key);
      path = *found;
    }
    auto cam = drivers::v4l2::V4l2Camera::open(sys, camera_config(c, path));
    if (!cam) return Status(cam.status()).prefix("%s: devices/%s: ", file.c_str(), slot.key);
    const hal::CameraMode m = (*cam)->mode();
    char line[200];
    std::snprintf(line, sizeof line, "%-9s %s (%s) %dx%d %s, %.2f ms, %d buffers\n", slot.key, path.c_str(),
                  (*cam)->card(), m.width, m.height, format_name(m.format), m.frame_interval_s * 1e3,
                  (*cam)->buffer_count());
    r->summary_ += line;
    *slot.camera = std::move(*cam);
  }
  if (d.strobe) {
    const rig::StrobeDevice& s = *d.strobe;
    drivers::gpiod::GpiodStrobeConfig cfg;
    cfg.strobe = drivers::gpiod::LineSpec{s.chip, s.line, s.offset, s.active_low};
    if (s.trigger_mode == rig::TriggerMode::external)
      cfg.trigger = drivers::gpiod::LineSpec{s.chip, s.trigger_line, s.trigger_offset, false};
    auto strobe = drivers::gpiod::GpiodStrobe::open(sys, lines, cfg);
    if (!strobe) return Status(strobe.status()).prefix("%s: devices/strobe: ", file.c_str());
    char line[200];
    std::snprintf(line, sizeof line, "strobe    %s line %s, %.2f ms pulse, %s\n", s.chip.c_str(),
                  s.line.empty() ? std::to_string(s.offset).c_str() : s.line.c_str(), s.width_ms,
                  s.trigger_mode == rig::TriggerMode::external ? "cameras triggered" : "cameras free-running");
    r->summary_ += line;
    r->strobe_ = std::move(*strobe);
  } else if (needs.strobe) {
    return missing("strobe", "the IR illuminator's GPIO line");
  }
  if (d.projector) {
    const rig::ProjectorDevice& p = *d.projector;
    drivers::drm::DrmConfig cfg;
    cfg.card = p.card;
    cfg.connector = p.connector;
    cfg.width = p.width;
    cfg.height = p.height;
    cfg.refresh_hz = p.refresh_hz;
    cfg.buffers = p.buffers;
    cfg.allow_atomic = p.atomic;
    cfg.writeback = needs.projector_writeback;
    auto proj = drivers::drm::DrmProjector::open(sys, kms, cfg);
    if (!proj) return Status(proj.status()).prefix("%s: devices/projector: ", file.c_str());
    const hal::DisplayMode m = (*proj)->mode();
    char line[200];
    std::snprintf(line, sizeof line, "projector %s %dx%d@%.2f Hz, CRTC %u, %s\n", p.card.c_str(), m.width, m.height,
                  m.refresh_hz, (*proj)->crtc_id(), (*proj)->atomic() ? "atomic" : "legacy");
    r->summary_ += line;
    r->projector_ = std::move(*proj);
  } else if (needs.projector) {
    return missing("projector", "the projector's DRM card");
  }
  return r;
}

Result<std::unique_ptr<HardwareRig>> HardwareRig::open_real(const rig::RigDevices& devices, const std::string& file,
                                                            const HardwareRigNeeds& needs) {
  auto kernel = std::make_unique<RealKernel>();
  auto r = open(devices, file, needs, kernel->sys, kernel->lines, kernel->kms);
  if (!r) return r.status();
  (*r)->kernel_ = std::move(kernel);
  return r;
}

HardwareRig::~HardwareRig() = default;

hal::Rig HardwareRig::rig() const noexcept {
  return hal::Rig{ir_left_.get(), ir_right_.get(), rgb_.get(), strobe_.get(), projector_.get()};
}

}  // namespace fabmark::cli
