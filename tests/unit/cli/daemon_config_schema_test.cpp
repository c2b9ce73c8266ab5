// SPDX-License-Identifier: MIT
// fabmarkd's config schema against the reader and the README: every key in the
// table is read, every number outside its range is refused naming the range, and
// the README's table is the schema's.
#include "app/cli/daemon_config_schema.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "app/cli/daemon_config.hpp"
#include "platform/atomic_file.hpp"
#include "tests/unit/generated_section.hpp"

namespace fabmark::cli {
namespace {

// A value of the key's type that the reader accepts.
std::string valid_value(const ConfigKey& k) {
  const std::string name = k.name;
  if (name == "rig") return "virtual";
  if (name == "rig_file") return "";  // only with a rig file: tested by the reader's own cases
  if (name == "object") return "cone";
  if (name == "appearance") return "covering";
  if (name == "texture") return "checker";
  switch (k.type) {
    case ConfigKeyType::text: return "/tmp/somewhere";
    case ConfigKeyType::flag: return "true";
    case ConfigKeyType::vector3: return "[0, -100, 300]";
    case ConfigKeyType::number:
    case ConfigKeyType::integer: {
      char v[32];
      std::snprintf(v, sizeof v, "%g",
                    k.type == ConfigKeyType::integer ? std::floor((k.lo + k.hi) / 2) : (k.lo + k.hi) / 2);
      return v;
    }
  }
  return "";
}

TEST(DaemonConfigSchema, EveryKeyOfTheTableIsReadWithAValueOfItsType) {
  for (const ConfigKey& k : daemon_config_keys()) {
    const std::string value = valid_value(k);
    if (value.empty()) continue;
    const std::string text = std::string(k.name) + ": " + value + "\n";
    const auto c = parse_config(text, "fabmarkd.yaml");
    EXPECT_TRUE(c.is_ok()) << text << c.status().c_str();
  }
}

TEST(DaemonConfigSchema, ANumberOutsideItsRangeIsRefusedNamingTheKeyAndTheRange) {
  int ranged = 0;
  for (const ConfigKey& k : daemon_config_keys()) {
    if (k.type != ConfigKeyType::number && k.type != ConfigKeyType::integer) continue;
    ++ranged;
    for (const double v : {k.lo - 1, k.hi + 1}) {
      char text[96];
      std::snprintf(text, sizeof text, "%s: %.0f\n", k.name, v);
      const auto c = parse_config(text, "fabmarkd.yaml");
      ASSERT_FALSE(c.is_ok()) << text;
      const std::string message = c.status().c_str();
      EXPECT_NE(message.find(std::string("fabmarkd.yaml: ") + k.name + ": "), std::string::npos) << message;
      char range[64];
      std::snprintf(range, sizeof range, k.type == ConfigKeyType::integer ? "%.0f" : "%g", k.hi);
      EXPECT_NE(message.find(range), std::string::npos) << message;
    }
  }
  EXPECT_EQ(ranged, 5);  // rate_hz, seed, hold_pose_s, specular, scanout_copy_period_s
}

TEST(DaemonConfigSchema, AKeyNotInTheTableIsRefusedWithTheNearestName) {
  const auto c = parse_config("rate_hzz: 5\n", "fabmarkd.yaml");
  ASSERT_FALSE(c.is_ok());
  EXPECT_STREQ(c.status().c_str(), "fabmarkd.yaml: rate_hzz: unknown key; did you mean 'rate_hz'?");
}

// The README's section between the markers is the generated table, byte for byte.
TEST(DaemonConfigSchema, TheReadmeTableIsTheSchemas) {
  const auto section = testing::generated_section(
      "README.md", "<!-- fabmarkd config keys: generated from app/cli/daemon_config_schema.cpp -->",
      "<!-- end of fabmarkd config keys -->");
  ASSERT_TRUE(section.is_ok()) << section.status().c_str();
  EXPECT_EQ(*section, daemon_config_table()) << "README.md's table differs from the schema; the schema's is:\n"
                                             << daemon_config_table();
}

}  // namespace
}  // namespace fabmark::cli
