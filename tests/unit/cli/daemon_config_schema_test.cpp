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
std::string valid_value(const yaml::Key& k) {
  const std::string name = k.path;
  if (name == "rig") return "virtual";
  if (name == "rig_file") return "";  // only with a rig file: tested by the reader's own cases
  if (name == "object") return "cone";
  if (name == "appearance") return "covering";
  if (name == "texture") return "checker";
  switch (k.type) {
    case yaml::KeyType::text: return "/tmp/somewhere";
    case yaml::KeyType::flag: return "true";
    case yaml::KeyType::vector3: return "[0, -100, 300]";
    case yaml::KeyType::number:
    case yaml::KeyType::integer: {
      char v[32];
      std::snprintf(
          v, sizeof v, "%g",
          k.type == yaml::KeyType::integer ? std::floor((k.range.lo + k.range.hi) / 2) : (k.range.lo + k.range.hi) / 2);
      return v;
    }
    case yaml::KeyType::map:
    case yaml::KeyType::map_list:
    case yaml::KeyType::matrix: return "";  // fabmarkd's config has none
  }
  return "";
}

TEST(DaemonConfigSchema, EveryKeyOfTheTableIsReadWithAValueOfItsType) {
  for (const yaml::Key& k : daemon_config_keys()) {
    const std::string value = valid_value(k);
    if (value.empty()) continue;
    const std::string text = std::string(k.path) + ": " + value + "\n";
    const auto c = parse_config(text, "fabmarkd.yaml");
    EXPECT_TRUE(c.is_ok()) << text << c.status().c_str();
  }
}

TEST(DaemonConfigSchema, ANumberOutsideItsRangeIsRefusedNamingTheKeyAndTheRange) {
  int ranged = 0;
  for (const yaml::Key& k : daemon_config_keys()) {
    if (k.type != yaml::KeyType::number && k.type != yaml::KeyType::integer) continue;
    ++ranged;
    for (const double v : {k.range.lo - 1, k.range.hi + 1}) {
      char text[96];
      std::snprintf(text, sizeof text, "%s: %.0f\n", k.path, v);
      const auto c = parse_config(text, "fabmarkd.yaml");
      ASSERT_FALSE(c.is_ok()) << text;
      const std::string message = c.status().c_str();
      EXPECT_NE(message.find(std::string("fabmarkd.yaml: ") + k.path + ": "), std::string::npos) << message;
      char range[64];
      std::snprintf(range, sizeof range, k.type == yaml::KeyType::integer ? "%.0f" : "%g", k.range.hi);
      EXPECT_NE(message.find(range), std::string::npos) << message;
    }
  }
  // rate_hz, seed, hold_pose_s, specular, scanout_copy_period_s, control_port, the two CPUs, the two priorities
  EXPECT_EQ(ranged, 10);
}

TEST(DaemonConfigSchema, AKeyNotInTheTableIsRefusedWithTheNearestName) {
  const auto c = parse_config("rate_hzz: 5\n", "fabmarkd.yaml");
  ASSERT_FALSE(c.is_ok());
  EXPECT_STREQ(c.status().c_str(), "fabmarkd.yaml: rate_hzz: unknown key; did you mean 'rate_hz'?");
}

// The README's section between the markers is the generated table, byte for byte.
TEST(DaemonConfigSchema, TheReadmeTableIsTheSchemas) {
  testing::expect_generated_table("README.md", "fabmarkd config", "app/cli/daemon_config_schema.cpp",
                                  daemon_config_table());
}

}  // namespace
}  // namespace fabmark::cli

namespace fabmark::cli {
namespace {

// An address as a person writes it: plain YAML, which OpenCV's parser alone would
// refuse ("Incorrect indentation" at the second dot).
TEST(DaemonConfig, AnUnquotedAddressIsReadAsText) {
  auto c = parse_config("rig: virtual\ncontrol_page: true\ncontrol_address: 0.0.0.0\ncontrol_port: 8080\n", "x.yaml");
  ASSERT_TRUE(c) << c.status().c_str();
  EXPECT_EQ(c->control_address, "0.0.0.0");
  EXPECT_TRUE(c->control_page);
  EXPECT_EQ(c->control_port, 8080);
  c = parse_config("control_address:   192.168.10.2  \n", "x.yaml");
  ASSERT_TRUE(c) << c.status().c_str();
  EXPECT_EQ(c->control_address, "192.168.10.2");
  // A number stays a number: rate_hz 1.5 is not quoted into a string.
  c = parse_config("rate_hz: 1.5\n", "x.yaml");
  ASSERT_TRUE(c) << c.status().c_str();
  EXPECT_DOUBLE_EQ(c->rate_hz, 1.5);
  // With a comment after it, as the board profile writes it; a '#' inside a word
  // is not a comment.
  c = parse_config("control_address: 0.0.0.0   # a phone on the network\nrate_hz: 30 # Hz\n", "x.yaml");
  ASSERT_TRUE(c) << c.status().c_str();
  EXPECT_EQ(c->control_address, "0.0.0.0");
  EXPECT_DOUBLE_EQ(c->rate_hz, 30);
  c = parse_config("texture_folder: /srv/a#b:c # uploads\n", "x.yaml");
  ASSERT_TRUE(c) << c.status().c_str();
  EXPECT_EQ(c->texture_folder, "/srv/a#b:c");
}

}  // namespace
}  // namespace fabmark::cli
