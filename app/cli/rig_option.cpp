// SPDX-License-Identifier: MIT
#include "app/cli/rig_option.hpp"

namespace fabmark::cli {

Result<rig::RigFile> rig_file_option(const Args& args) {
  if (!args.has("rig")) return rig::perfect_rig_file(rig::VirtualWorld::paper_default());
  if (args.get_all("rig").size() > 1)
    return Status::error(ErrorCode::invalid_argument, "--rig given %zu times: give one rig file",
                         args.get_all("rig").size());
  return rig::read_rig_file(args.get("rig", ""));
}

Result<rig::VirtualWorld> virtual_world_option(const Args& args) {
  auto file = rig_file_option(args);
  if (!file) return file.status();
  return rig::virtual_world(*file);
}

}  // namespace fabmark::cli
