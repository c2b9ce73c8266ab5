// SPDX-License-Identifier: MIT
// `--rig RIG.yaml`, the option every command that needs a rig takes. `--rig
// perfect` is the built-in virtual rig with the world's truth as its calibration
// (for comparisons only: no real rig has it).
#pragma once

#include <string>
#include "app/cli/args.hpp"

#include "app/rig/rig_file.hpp"

namespace fabmark::cli {

// The file named by --rig; without --rig, the perfect file of the built-in world.
Result<rig::RigFile> rig_file_option(const Args& args);

// What the appliance estimates with: the file named by --rig; without it, the
// built-in virtual rig as `fabmark calibrate rig` measured it (calibrated once and
// cached, rig_calibration_run.hpp), never the world's truth.
struct ApplianceRig {
  rig::RigFile file;
  std::string name;  // for messages and reports: the file's path
};
Result<ApplianceRig> appliance_rig_option(const Args& args, bool progress);
// The world the virtual rig renders for --rig (rig::virtual_world).
Result<rig::VirtualWorld> virtual_world_option(const Args& args);

}  // namespace fabmark::cli
