// SPDX-License-Identifier: MIT
#include "app/cli/args.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace fabmark::cli {
namespace {

// Parses a command line given as words (argv without the program).
Result<Args> parse(std::vector<std::string> words, const std::set<std::string>& switches = {"json"},
                   const std::set<std::string>& repeatable = {}) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  return Args::parse(static_cast<int>(argv.size()), argv.data(), 0, switches, repeatable);
}

TEST(Args, ValuesSwitchesAndPositionals) {
  auto a = parse({"--left", "l.png", "--rate=20", "--json", "pos"});
  ASSERT_TRUE(a.is_ok()) << a.status().c_str();
  EXPECT_EQ(a->get("left", ""), "l.png");
  EXPECT_EQ(*a->number("rate", 0, 1, 1000), 20);
  EXPECT_TRUE(a->has("json"));
  EXPECT_EQ(a->positional(), std::vector<std::string>{"pos"});
}

TEST(Args, ARepeatedSingleValueOptionIsRefused) {
  auto a = parse({"--left", "a.png", "--left", "b.png"});
  EXPECT_EQ(a.status().code(), ErrorCode::invalid_argument);
  EXPECT_EQ(a.status().message(), "--left given more than once: give it once");
  EXPECT_EQ(parse({"--rate=5", "--rate", "6"}).status().message(), "--rate given more than once: give it once");
  EXPECT_EQ(parse({"--json", "--json"}).status().message(), "--json given more than once: give it once");
}

TEST(Args, AnOptionThatGathersAListMayRepeat) {
  auto a = parse({"--left", "a.png", "--left", "b.png", "--right", "c.png"}, {}, {"left", "right"});
  ASSERT_TRUE(a.is_ok()) << a.status().c_str();
  EXPECT_EQ(a->get_all("left"), (std::vector<std::string>{"a.png", "b.png"}));
  EXPECT_EQ(a->get_all("right"), std::vector<std::string>{"c.png"});
}

TEST(Args, RangesNameTheOptionAndTheRange) {
  auto a = parse({"--rate", "-5", "--seconds", "0", "--seed", "x", "--frames", "1e3"});
  ASSERT_TRUE(a.is_ok()) << a.status().c_str();
  EXPECT_EQ(a->number("rate", 0, 1, 1000).status().message(), "--rate -5: expected a number from 1 to 1000");
  EXPECT_EQ(a->number("seconds", 10, 0.5, 86400).status().message(),
            "--seconds 0: expected a number from 0.5 to 86400");
  EXPECT_EQ(a->integer("seed", 1, 0, 100).status().message(), "--seed x: expected a whole number from 0 to 100");
  EXPECT_EQ(a->integer("frames", 1, 1, 100).status().message(), "--frames 1e3: expected a whole number from 1 to 100");
  EXPECT_EQ(parse({"--rate", "nan"})->number("rate", 0, 1, 1000).status().message(),
            "--rate nan: expected a number from 1 to 1000");
  EXPECT_EQ(*a->number("speed", 7, 0, 10), 7);  // absent: the fallback
}

TEST(Args, SwitchesAreStrict) {
  for (const char* on : {"--json=true", "--json=1"}) {
    auto a = parse({on});
    ASSERT_TRUE(a.is_ok()) << on;
    EXPECT_TRUE(a->has("json")) << on;
  }
  for (const char* off : {"--json=false", "--json=0"}) {
    auto a = parse({off});
    ASSERT_TRUE(a.is_ok()) << off;
    EXPECT_FALSE(a->has("json")) << off;
  }
  for (const char* bad : {"--json=no", "--json=yes", "--json=", "--json=TRUE"}) {
    const std::string value = std::string(bad).substr(7);
    EXPECT_EQ(parse({bad}).status().message(), "--json=" + value + ": expected true, false, 1 or 0 (or --json alone)")
        << bad;
  }
}

TEST(Args, AValueOptionAtTheEndNeedsItsValue) {
  EXPECT_EQ(parse({"--left"}).status().message(), "--left needs a value");
}

}  // namespace
}  // namespace fabmark::cli
