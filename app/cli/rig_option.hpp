// SPDX-License-Identifier: MIT
// `--rig RIG.yaml`, the option every command that needs a rig takes: the rig file,
// or without it the built-in virtual rig with a perfect calibration.
#pragma once

#include "app/cli/args.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark::cli {

Result<rig::RigFile> rig_file_option(const Args& args);
// The world the virtual rig renders for --rig (rig::virtual_world).
Result<rig::VirtualWorld> virtual_world_option(const Args& args);

}  // namespace fabmark::cli
