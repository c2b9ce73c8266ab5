// SPDX-License-Identifier: MIT
// `fabmark eval pose` as a user runs it, cut to the cone, the quick poses and one
// repeat: the means are over the correct frames, so the frames they leave out must
// be reported beside them as rates (issue 16). Checked on the cone's own layout and
// on a layout with too few markers to give any pose, where every frame is lost and
// there is no mean to report.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "app/markers/layout_io.hpp"
#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

using testing::run_fabmark;
using testing::ScratchDir;

struct PoseCase {
  std::string appearance;
  int correct = -1, ambiguous = -1, wrong = -1, not_found = -1, frames = -1;
  double wrong_rate = -1, lost_rate = -1;
};

// The number after `"key": ` from `from` on; -1 when the key is missing.
double number_after(const std::string& json, const std::string& key, std::size_t from) {
  const std::size_t at = json.find("\"" + key + "\": ", from);
  return at == std::string::npos ? -1 : std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

// The cases of the JSON the command prints, one object per line.
std::vector<PoseCase> read_cases(const std::string& json) {
  std::vector<PoseCase> cases;
  for (std::size_t at = json.find("{\"object\""); at != std::string::npos; at = json.find("{\"object\"", at + 1)) {
    PoseCase c;
    const std::size_t a = json.find("\"appearance\": \"", at) + 15;
    c.appearance = json.substr(a, json.find('"', a) - a);
    c.correct = static_cast<int>(number_after(json, "correct", at));
    c.ambiguous = static_cast<int>(number_after(json, "ambiguous", at));
    c.wrong = static_cast<int>(number_after(json, "wrong", at));
    c.not_found = static_cast<int>(number_after(json, "not_found", at));
    c.frames = static_cast<int>(number_after(json, "frames", at));
    c.wrong_rate = number_after(json, "wrong_rate", at);
    c.lost_rate = number_after(json, "lost_rate", at);
    cases.push_back(c);
  }
  return cases;
}

constexpr const char* kQuick = "eval pose --objects cone --quick --repeats 1 --json";

TEST(EvalPoseCli, ReportsWrongAndLostFramesAsRatesBesideTheMeans) {
  ScratchDir tmp("fabmark_eval_pose_");
  const auto r = run_fabmark(std::string(kQuick) + " --plot " + tmp.path("p.png"), false);
  ASSERT_EQ(r.status, 0) << r.out;  // 1 would mean a wrong identification
  const auto cases = read_cases(r.out);
  ASSERT_EQ(cases.size(), 3u) << r.out;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.appearance);
    // --quick: 4 locations and 4 orientations, one repeat each.
    ASSERT_EQ(c.frames, 8);
    EXPECT_EQ(c.correct + c.ambiguous + c.wrong + c.not_found, c.frames);
    // The JSON prints 4 decimals: half of 1e-4 is the rounding.
    EXPECT_NEAR(c.wrong_rate, static_cast<double>(c.wrong) / c.frames, 0.5e-4);
    EXPECT_NEAR(c.lost_rate, static_cast<double>(c.not_found + c.ambiguous) / c.frames, 0.5e-4);
    EXPECT_EQ(c.wrong_rate, 0.0);  // the paper's target: no wrong identification
  }
}

TEST(EvalPoseCli, ALayoutThatCannotGiveAPoseLosesEveryFrame) {
  ScratchDir tmp("fabmark_eval_pose_two_");
  // Two markers: a rigid pose needs three points, so no frame can be found; the
  // means have nothing to average and the lost rate must say so. (`layout spread`
  // makes at least three; the third is dropped here.)
  const auto three = run_fabmark("layout spread --object cone --markers 3 --size 12 -o " + tmp.path("three.yaml"));
  ASSERT_EQ(three.status, 0) << three.out;
  auto layout = markers::read_layout(tmp.path("three.yaml"));
  ASSERT_TRUE(layout) << layout.status().c_str();
  layout->markers.pop_back();
  layout->compute_distances();
  ASSERT_TRUE(markers::write_layout(tmp.path("two.yaml"), *layout));
  const auto r = run_fabmark(
      std::string(kQuick) + " --cone-layout " + tmp.path("two.yaml") + " --plot " + tmp.path("p.png"), false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto cases = read_cases(r.out);
  ASSERT_EQ(cases.size(), 3u) << r.out;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.appearance);
    EXPECT_EQ(c.correct, 0);
    EXPECT_EQ(c.lost_rate, 1.0);
    EXPECT_EQ(c.wrong_rate, 0.0);
  }
  // No correct frame, no mean: null, not a perfect-looking 0.
  EXPECT_NE(r.out.find("\"position_mm\": {\"mean\": null"), std::string::npos) << r.out;
  // The text table carries the rates too.
  const auto text = run_fabmark("eval pose --objects cone --quick --repeats 1 --cone-layout " + tmp.path("two.yaml") +
                                    " --plot " + tmp.path("q.png"),
                                false);
  ASSERT_EQ(text.status, 0) << text.out;
  EXPECT_NE(text.out.find("lost rate"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("100.0%"), std::string::npos) << text.out;
}

}  // namespace
}  // namespace fabmark
