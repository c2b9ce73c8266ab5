// SPDX-License-Identifier: MIT
// The keys of fabmarkd's config file, once: the reader takes each key's name and
// range from here, and the README's table is this one
// (DaemonConfigSchema.TheReadmeTableIsTheSchemas), so the documentation cannot
// drift from what is accepted.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace fabmark::cli {

enum class ConfigKeyType { text, number, integer, flag, vector3 };

struct ConfigKey {
  const char* name;
  ConfigKeyType type;
  double lo = 0, hi = 0;  // number and integer: the range accepted, inclusive
  const char* fallback;   // what an absent key means
  const char* meaning;
};

std::span<const ConfigKey> daemon_config_keys();
// The entry of `name`; every name the reader uses is in the table (a name that
// is not is a programming error and aborts).
const ConfigKey& daemon_config_key(std::string_view name);
// The table as Markdown: key, type (with the range), default, meaning.
std::string daemon_config_table();

}  // namespace fabmark::cli
