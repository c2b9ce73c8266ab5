// SPDX-License-Identifier: MIT
// The keys of fabmarkd's config file, once: the reader takes each key's name and
// range from here, and the README's table is this one
// (DaemonConfigSchema.TheReadmeTableIsTheSchemas), so the documentation cannot
// drift from what is accepted.
#pragma once

#include <span>
#include <string>

#include "app/rig/yaml_file.hpp"

namespace fabmark::cli {

std::span<const yaml::Key> daemon_config_keys();
// The table as Markdown (yaml::key_table).
std::string daemon_config_table();

}  // namespace fabmark::cli
