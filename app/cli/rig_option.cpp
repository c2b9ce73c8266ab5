// SPDX-License-Identifier: MIT
#include "app/cli/rig_option.hpp"

#include "app/cli/rig_calibration_run.hpp"

namespace fabmark::cli {

Result<rig::RigFile> rig_file_option(const Args& args) {
  if (!args.has("rig") || args.get("rig", "") == "perfect")
    return rig::perfect_rig_file(rig::VirtualWorld::paper_default());
  if (args.get_all("rig").size() > 1)
    return Status::error(ErrorCode::invalid_argument, "--rig given %zu times: give one rig file",
                         args.get_all("rig").size());
  return rig::read_rig_file(args.get("rig", ""));
}

Result<ApplianceRig> appliance_rig_option(const Args& args, bool progress) {
  if (args.has("rig")) {
    auto file = rig_file_option(args);
    if (!file) return file.status();
    const std::string name = args.get("rig", "");
    return ApplianceRig{std::move(*file), name == "perfect" ? "perfect calibration (the simulator's truth)" : name};
  }
  const rig::VirtualWorld world = rig::VirtualWorld::paper_default();
  auto path = cached_virtual_calibration(world, default_cache_dir(), progress);
  if (!path) return path.status();
  auto file = rig::read_rig_file(*path);
  if (!file) return file.status();
  return ApplianceRig{std::move(*file), *path};
}

Result<rig::VirtualWorld> virtual_world_option(const Args& args) {
  auto file = rig_file_option(args);
  if (!file) return file.status();
  return rig::virtual_world(*file);
}

}  // namespace fabmark::cli
