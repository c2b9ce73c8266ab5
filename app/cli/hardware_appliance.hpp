// SPDX-License-Identifier: MIT
// The appliance assembled on real devices: the rig file's calibration for the
// tracker and the projector, the marker layout of the printed object, the devices
// of its `devices:` section. The same loop and stages as on the virtual rig
// (virtual_appliance.hpp); only the rig under them differs.
#pragma once

#include <memory>
#include <string>

#include <string>
#include <vector>
#include "app/cli/hardware_rig.hpp"
#include "app/markers/layout.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/compensation_inputs.hpp"

#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark::cli {

struct HardwareApplianceOptions {
  rig::RigFile rig;
  std::string rig_name;
  std::string layout_path;  // the printed object's marker layout (fabmark layout / fabmark place)
  // Closed-loop compensation (the RGB camera and the measured projection) instead
  // of cross-hairs on the markers; the printed appearance sets A(0).
  bool compensation = false;
  markers::Appearance appearance = markers::Appearance::naive;
  compensation::SurfaceTexture texture;                    // what the compensation shows on the object
  std::shared_ptr<compensation::TextureLibrary> textures;  // the images texture.image names (null: none)
  std::string bunny_ply;                                   // where the bunny's mesh is, if the layout names "bunny"
  double rate_hz = 0;         // 0: the slower of the IR cameras' rate and the projector's refresh
  bool scanout_copy = false;  // the projector's writeback connector attached (DrmProjector::request_scanout_copy)
  // Further printed objects tracked beside the first, each by its layout file
  // (pipeline::ObjectsRegistrationStage; cross-hairs on each, or each compensated).
  std::vector<std::string> further_layout_paths;
};

class HardwareAppliance {
 public:
  // Opens the devices (`open_rig` turns the devices section into a HardwareRig: the
  // real kernel in the daemon, fakes in tests) and checks them against the
  // calibration: image sizes, the projector's mode, the cameras' formats.
  using RigOpener = Result<std::unique_ptr<HardwareRig>> (*)(const rig::RigDevices&, const std::string&,
                                                             const HardwareRigNeeds&, void* context);
  static Result<std::unique_ptr<HardwareAppliance>> create(const HardwareApplianceOptions& options,
                                                           pipeline::ApplianceConfig config,
                                                           RigOpener open_rig = nullptr, void* context = nullptr);
  pipeline::Appliance& appliance() noexcept { return *appliance_; }
  HardwareRig& devices() noexcept { return *devices_; }
  // Null when compensation is off.
  pipeline::CompensationStage* compensation() noexcept { return compensation_.get(); }
  const markers::MarkerLayout& layout() const noexcept { return layouts_.front(); }
  // Every object's layout, the first first.
  const std::vector<markers::MarkerLayout>& layouts() const noexcept { return layouts_; }
  double rate_hz() const noexcept { return rate_hz_; }

 private:
  HardwareAppliance() = default;
  std::vector<markers::MarkerLayout> layouts_;
  std::unique_ptr<HardwareRig> devices_;
  std::unique_ptr<pipeline::PoseStage> tracker_;
  std::unique_ptr<pipeline::CrosshairStage> projection_;
  geometry::TriangleMesh mesh_;                             // compensation: the printed object
  std::vector<geometry::TriangleMesh> further_meshes_;      // compensation: the further objects
  std::unique_ptr<pipeline::MeasuredProjection> measured_;  // compensation: the stage refers to its map
  std::unique_ptr<pipeline::CompensationStage> compensation_;
  std::unique_ptr<pipeline::Appliance> appliance_;
  double rate_hz_ = 0;
};

}  // namespace fabmark::cli
