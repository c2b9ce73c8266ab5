// SPDX-License-Identifier: MIT
// The rig on real devices: the rig file's `devices:` section opened with the
// drivers (V4L2 cameras, the gpiod strobe, the DRM projector) and offered as a
// hal::Rig, the way app/sim's SimRig offers the virtual devices. Only app/cli
// chooses between the two (ARCHITECTURE.md).
#pragma once

#include <memory>
#include <string>

#include "app/rig/rig_devices.hpp"
#include "drivers/drm/drm_projector.hpp"
#include "drivers/drm/kms_device.hpp"
#include "drivers/gpiod/gpio_lines.hpp"
#include "drivers/gpiod/gpiod_strobe.hpp"
#include "drivers/sys/sys.hpp"
#include "drivers/v4l2/v4l2_camera.hpp"
#include "hal/rig.hpp"

namespace fabmark::cli {

struct HardwareRigNeeds {
  bool ir_pair = true;
  bool rgb = false;
  bool strobe = true;
  bool projector = true;
  bool projector_writeback = false;  // attach the card's writeback connector (scan-out copies)
};

class HardwareRig {
 public:
  // Opens what `needs` asks for (and whatever else the section lists, for the
  // bench). `file` names the rig file in messages. The devices' system calls and
  // libraries: `sys`, `lines`, `kms` (the real ones in the daemon, fakes in tests);
  // they must outlive the rig.
  static Result<std::unique_ptr<HardwareRig>> open(const rig::RigDevices& devices, const std::string& file,
                                                   const HardwareRigNeeds& needs, drivers::Sys& sys,
                                                   drivers::gpiod::GpioLines& lines, drivers::drm::KmsDevice& kms);
  // The real kernel: RealSys, libgpiod, libdrm, owned by the rig.
  static Result<std::unique_ptr<HardwareRig>> open_real(const rig::RigDevices& devices, const std::string& file,
                                                        const HardwareRigNeeds& needs);

  ~HardwareRig();
  HardwareRig(const HardwareRig&) = delete;
  HardwareRig& operator=(const HardwareRig&) = delete;

  [[nodiscard]] hal::Rig rig() const noexcept;
  drivers::v4l2::V4l2Camera* ir_left() noexcept { return ir_left_.get(); }
  drivers::v4l2::V4l2Camera* ir_right() noexcept { return ir_right_.get(); }
  drivers::v4l2::V4l2Camera* rgb() noexcept { return rgb_.get(); }
  drivers::gpiod::GpiodStrobe* strobe() noexcept { return strobe_.get(); }
  drivers::drm::DrmProjector* projector() noexcept { return projector_.get(); }
  // One line per device: what was opened and how ("ir_left /dev/video0 (vivid) 640x480 GREY ...").
  [[nodiscard]] const std::string& summary() const noexcept { return summary_; }

 private:
  HardwareRig() = default;
  struct RealKernel;
  std::unique_ptr<RealKernel> kernel_;  // declared first: destroyed last, after the devices it serves
  std::unique_ptr<drivers::v4l2::V4l2Camera> ir_left_, ir_right_, rgb_;
  std::unique_ptr<drivers::gpiod::GpiodStrobe> strobe_;
  std::unique_ptr<drivers::drm::DrmProjector> projector_;
  std::string summary_;
};

}  // namespace fabmark::cli
