// SPDX-License-Identifier: MIT
// `fabmark place` as a user runs it, at a tiny size: the layout file, the JSON
// summary, the two pictures, resuming from the checkpoint, and refusals.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/image/image_io.hpp"
#include "app/markers/layout_io.hpp"
#include "platform/atomic_file.hpp"
#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

using testing::CommandRun;
CommandRun run(const std::string& args) { return testing::run_fabmark(args); }

// The number after `"key": `, searched from `section`'s key on (empty: the start).
double json_number(const std::string& text, const std::string& key, const std::string& section = "") {
  const auto from = section.empty() ? 0 : text.find("\"" + section + "\": ");
  if (from == std::string::npos) return -1;
  const auto at = text.find("\"" + key + "\": ", from);
  return at == std::string::npos ? -1 : std::stod(text.substr(at + key.size() + 4));
}
int json_int(const std::string& text, const std::string& key, const std::string& section = "") {
  return static_cast<int>(json_number(text, key, section));
}

class PlaceCli : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return scratch_.path(name); }
  testing::ScratchDir scratch_{"fabmark_place_"};
};

constexpr const char* kShape = "--n-seed 8 --n-family 3 --viewpoints 12 --markers-min 8 --markers-start 10";
const std::string kTiny = std::string(kShape) + " --n-loop 4";

TEST_F(PlaceCli, WritesTheLayoutTheReportAndResumes) {
  const std::string layout = path("cone.yaml");
  const CommandRun r = run(std::string("place --object cone ") + kTiny + " -o " + layout + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const int markers = json_int(r.out, "markers");
  EXPECT_EQ(json_int(r.out, "viewpoints"), 12);
  EXPECT_EQ(json_int(r.out, "evaluations"), 8 + 4 * 6);
  // The search is worth running even at this size: on the faithful check (render,
  // track, compare with the truth; the same viewpoints for all three layouts) the
  // GA's layout beats both baselines of its marker count by at least
  // ceil(0.053 * 12) = 1 viewpoint. 5.3% is the share of the cone's viewpoints on
  // which the fast model the GA searched on and the faithful check disagree
  // (94.7% agreement, app/placement/README.md), mostly where one render's noise
  // decides; a tie would show nothing. Measured: GA 10, random 9, spread 9 of 12.
  const int valid = json_int(r.out, "valid_viewpoints");
  const int margin = static_cast<int>(std::ceil((1 - 0.947) * 12));
  const int random = json_int(r.out, "random", "baselines"), spread = json_int(r.out, "spread", "baselines");
  ASSERT_GE(random, 0) << r.out;  // -1: missing, or (spread) could not be made
  ASSERT_GE(spread, 0) << r.out;
  EXPECT_GE(valid, random + margin) << r.out;
  EXPECT_GE(valid, spread + margin) << r.out;
  // The faithful and fast counts of the GA's layout differ by no more than the
  // viewpoints on which the two verdicts disagree (the reported agreement).
  const int fast = json_int(r.out, "ga", "fast_valid");
  ASSERT_GE(fast, 0) << r.out;
  const auto disagree = static_cast<int>(std::lround((1 - json_number(r.out, "ga", "agreement")) * 12));
  EXPECT_LE(std::abs(valid - fast), disagree) << r.out;
  // The held-out score: as many viewpoints as --viewpoints, drawn apart from the
  // search's, each layout's counts consistent (valid on servable viewpoints is
  // part of all valid, invalid of the servable is the rest of them).
  EXPECT_EQ(json_int(r.out, "viewpoints", "held_out"), 12) << r.out;
  const int servable = json_int(r.out, "servable", "held_out");
  EXPECT_GE(servable, 0) << r.out;
  EXPECT_LE(servable, 12) << r.out;
  for (const char* name : {"ga", "best_random", "spread"}) {
    const int held_valid = json_int(r.out, name, "held_out"), invalid = json_int(r.out, name, "invalid_servable");
    EXPECT_GE(held_valid, 0) << name << r.out;
    EXPECT_GE(invalid, 0) << name << r.out;
    EXPECT_LE(invalid, servable) << name << r.out;
    EXPECT_GE(held_valid, servable - invalid) << name << r.out;
    EXPECT_LE(held_valid, 12) << name << r.out;
  }
  auto read = markers::read_layout(layout);
  ASSERT_TRUE(read) << read.status().c_str();
  EXPECT_EQ(static_cast<int>(read->markers.size()), markers);
  EXPECT_GE(markers, 8);
  EXPECT_LE(markers, 25);
  for (const char* png : {"cone_viewpoints.png", "cone_fitness.png"}) {
    auto img = image::read_image(path(png));
    ASSERT_TRUE(img) << png;
    EXPECT_GT(img->cols, 400);
  }
  // Resuming the finished run gives the same layout, byte for byte.
  const auto first = read_file(layout);
  ASSERT_TRUE(first);
  const CommandRun again = run(std::string("place --object cone ") + kTiny + " -o " + layout + " --json --resume");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("resumed"), std::string::npos);
  EXPECT_EQ(*read_file(layout), *first);
  // Resuming the finished run with more loops extends it: the same layout, byte for
  // byte, as a run that asked for 8 loops from the start.
  const std::string eight = std::string("place --object cone ") + kShape + " --n-loop 8";
  const CommandRun extended = run(eight + " -o " + layout + " --json --resume");
  ASSERT_EQ(extended.status, 0) << extended.out;
  EXPECT_NE(extended.out.find("resumed"), std::string::npos);
  EXPECT_EQ(json_int(extended.out, "evaluations"), 8 + 8 * 6);
  const CommandRun direct = run(eight + " -o " + path("direct.yaml") + " --json");
  ASSERT_EQ(direct.status, 0) << direct.out;
  EXPECT_EQ(*read_file(layout), *read_file(path("direct.yaml")));
  // Asking for fewer loops than the checkpoint has done is refused, with the number.
  const CommandRun shorter =
      run(std::string("place --object cone ") + kShape + " --n-loop 2 -o " + layout + " --resume");
  EXPECT_EQ(shorter.status, 1);
  EXPECT_NE(shorter.out.find("has done 8 loops"), std::string::npos) << shorter.out;
  // A checkpoint from another run is refused, and says why.
  const CommandRun other = run(std::string("place --object cone ") + kTiny + " --seed 2 -o " + layout + " --resume");
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.out.find("belongs to a run with other"), std::string::npos) << other.out;
}

TEST_F(PlaceCli, RefusesBadInputWithAMessage) {
  CommandRun r = run(std::string("place --object cone ") + kTiny + " -o " + path("a.yaml") + "," + path("b.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("one layout file per object"), std::string::npos) << r.out;
  r = run(std::string("place --object cone --n-seed 1 -o ") + path("a.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--n-seed 1"), std::string::npos) << r.out;
  r = run(std::string("place --object cone ") + kTiny + " -o " + path("no/such/folder/a.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("does not exist"), std::string::npos) << r.out;
  r = run(std::string("place --object no_such_mesh.ply -o ") + path("a.yaml"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no_such_mesh.ply"), std::string::npos) << r.out;
  ASSERT_TRUE(write_file_atomic(path("bad.ckpt"), std::string_view("garbage")));
  r = run(std::string("place --object cone ") + kTiny + " -o " + path("a.yaml") + " --checkpoint " + path("bad.ckpt") +
          " --resume");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("bad.ckpt"), std::string::npos) << r.out;
  r = run(std::string("place --object cone ") + kTiny + " --coverage 1.5 -o " + path("a.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--coverage"), std::string::npos) << r.out;
  r = run(std::string("place --object cone,bunny ") + kTiny + " --coverage 0.9 -o " + path("a.yaml") + "," +
          path("b.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("one object at a time"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(path("a.yaml")));  // nothing written on a refusal
}

// The JSON object after `"key": {` (up to its closing brace; no nested braces but the steps').
std::string json_object(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\": {");
  if (at == std::string::npos) return "";
  const auto end = text.find("]}", at);
  return text.substr(at, end == std::string::npos ? std::string::npos : end + 2 - at);
}

TEST_F(PlaceCli, CoverageFindsTheFewestMarkersThatReachIt) {
  const std::string layout = path("fewest.yaml");
  const CommandRun r =
      run(std::string("place --object cone ") + kTiny + " --markers-max 12 --coverage 0.75 -o " + layout + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const int servable = json_int(r.out, "servable"), needed = json_int(r.out, "needed");
  EXPECT_EQ(json_int(r.out, "viewpoints"), 12) << r.out;
  ASSERT_GT(servable, 0) << r.out;
  EXPECT_EQ(needed, static_cast<int>(std::ceil(0.75 * servable - 1e-9))) << r.out;
  const std::string ga = json_object(r.out, "ga");
  ASSERT_FALSE(ga.empty()) << r.out;
  EXPECT_NE(ga.find("\"reached\": true"), std::string::npos) << ga;
  const int fewest = json_int(ga, "markers");
  EXPECT_GE(json_int(ga, "valid_servable"), needed) << ga;
  EXPECT_GE(fewest, 3) << ga;
  EXPECT_LE(fewest, 12) << ga;
  // Bisection from --markers-max down: the answer was tried and reached, and one
  // marker fewer was tried and fell short (or the answer is 3, the fewest a pose needs).
  const std::string answer = "{\"markers\": " + std::to_string(fewest) + ", ";
  EXPECT_NE(ga.find("\"steps\": [{\"markers\": 12, "), std::string::npos) << ga;
  EXPECT_NE(ga.find(answer), std::string::npos) << ga;
  if (fewest > 3) {
    const std::string one_fewer = "{\"markers\": " + std::to_string(fewest - 1) + ", \"valid_servable\": ";
    const auto at = ga.find(one_fewer);
    ASSERT_NE(at, std::string::npos) << ga;
    EXPECT_LT(std::stoi(ga.substr(at + one_fewer.size())), needed) << ga;
  }
  // The layout written is the answer, and its printed area is its rings' discs.
  auto read = markers::read_layout(layout);
  ASSERT_TRUE(read) << read.status().c_str();
  EXPECT_EQ(static_cast<int>(read->markers.size()), fewest);
  double area = 0;
  for (const auto& m : read->markers) area += 3.14159265358979 * m.size * m.size / 4;
  EXPECT_NEAR(json_number(ga, "area_mm2"), area, 0.05 + 1e-9) << ga;  // printed to 0.1 mm^2
  EXPECT_NEAR(json_number(ga, "surface_fraction"), area / json_number(r.out, "surface_mm2"), 5e-5 + 1e-6) << ga;
  const std::string spread = json_object(r.out, "spread");
  ASSERT_FALSE(spread.empty()) << r.out;
  EXPECT_GE(json_int(spread, "markers"), 3) << spread;
  auto img = image::read_image(path("fewest_viewpoints.png"));
  ASSERT_TRUE(img) << img.status().c_str();
}

}  // namespace
}  // namespace fabmark
