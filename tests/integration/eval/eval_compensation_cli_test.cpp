// SPDX-License-Identifier: MIT
// `fabmark eval compensation` as a user runs it, cut to four iterations, on the
// virtual rig as calibration on the rig measured it (the suite's cached rig file):
// the JSON (cases with appearance, method, per-iteration RGB errors and image
// metrics; the poses the tracker gave the stage), the section 4.3 claims the
// numbers must bear out, the pictures, and refusals.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "app/image/image_io.hpp"
#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

struct Case {
  std::string appearance, method;
  std::vector<std::vector<double>> errors;  // per iteration, R G B
};

// The objects of the array under `key` (up to the key `next` that follows it) that
// carry "appearance", "method" and "error_per_iteration": a reader for exactly
// what the command prints.
std::vector<Case> read_cases(const std::string& json, const std::string& key, const std::string& next) {
  std::vector<Case> cases;
  std::size_t at = json.find("\"" + key + "\": [");
  const std::size_t end = json.find("\"" + next + "\": [");
  if (at == std::string::npos || end == std::string::npos) return cases;
  const auto string_after = [&](const std::string& field, std::size_t from) {
    const std::size_t k = json.find("\"" + field + "\": \"", from);
    if (k == std::string::npos || k > end) return std::string();
    const std::size_t v = k + field.size() + 5;
    return json.substr(v, json.find('"', v) - v);
  };
  while ((at = json.find("{\"appearance\"", at)) != std::string::npos && at < end) {
    Case c;
    c.appearance = string_after("appearance", at);
    c.method = string_after("method", at);
    std::size_t p = json.find("\"error_per_iteration\": [", at) + 24;
    while (json[p] == '[') {
      std::vector<double> rgb;
      char* next = nullptr;
      const char* q = json.c_str() + p + 1;
      for (int k = 0; k < 3; ++k) {
        rgb.push_back(std::strtod(q, &next));
        q = next + (k < 2 ? 2 : 0);  // past ", "
      }
      c.errors.push_back(rgb);
      p = static_cast<std::size_t>(q - json.c_str()) + 1;  // past ']'
      if (json.compare(p, 2, ", ") == 0) p += 2;
    }
    cases.push_back(c);
    at = p;
  }
  return cases;
}

double mean3(const std::vector<double>& e) { return (e[0] + e[1] + e[2]) / 3.0; }

class EvalCompensationCli : public ::testing::Test {
 protected:
  testing::ScratchDir scratch_{"fabmark_evalcomp_"};
  const std::filesystem::path& dir_ = scratch_.dir();
};

// The metrics of one iteration of one case: {"object": {...}, "markers": ..., "rest": ...}.
double metric(const std::string& json, const std::string& appearance, const std::string& method, int iteration,
              const std::string& region, const std::string& name) {
  const std::size_t c = json.find("{\"appearance\": \"" + appearance + "\", \"method\": \"" + method + "\"");
  if (c == std::string::npos) return -1;
  std::size_t at = json.find("\"metrics_per_iteration\": [", c);
  for (int k = 0; k <= iteration && at != std::string::npos; ++k) at = json.find("{\"object\"", at + 1);
  if (at == std::string::npos) return -1;
  at = json.find("\"" + region + "\": {", at);
  at = json.find("\"" + name + "\": ", at);
  return at == std::string::npos ? -1 : std::strtod(json.c_str() + at + name.size() + 4, nullptr);
}

TEST_F(EvalCompensationCli, JsonCasesPicturesAndThePaperClaims) {
  const auto r = testing::run_fabmark(
      "eval compensation --iterations 4 --moving-seconds 0.6 --json --out " + dir_.string(), false);
  ASSERT_EQ(r.status, 0) << r.out;
  // The moving object, each speed for both ways of keeping A: levels in range, and A
  // kept on the surface no worse than per camera pixel standing and at 0.1 m/s (what
  // the surface memory is for: a capture is learnt where it was exposed).
  const auto moving = [&](const std::string& way, const std::string& speed) {
    const std::size_t w = r.out.find("\"" + way + "\": {\"static\"");
    if (w == std::string::npos) return -1.0;
    const std::size_t k = r.out.find("\"" + speed + "\": ", w);
    return k == std::string::npos ? -1.0 : std::strtod(r.out.c_str() + k + speed.size() + 4, nullptr);
  };
  for (const char* way : {"surface", "camera_space_reset"}) {
    for (const char* speed : {"static", "0.1", "0.25"}) {
      const double e = moving(way, speed);
      EXPECT_TRUE(e > 0 && e <= 255) << way << " " << speed << ": " << e;
    }
  }
  EXPECT_NE(r.out.find("\"moving\": {\"static\": "), std::string::npos);
  // Against the motion-blurred target: a still object has no blur, so standing the two
  // scores are the same captures against the same target.
  EXPECT_EQ(moving("moving_blurred_target", "static"), moving("moving", "static"));
  EXPECT_TRUE(moving("moving_blurred_target", "0.25") > 0 && moving("moving_blurred_target", "0.25") <= 255);
  EXPECT_LE(moving("surface", "static"), moving("camera_space_reset", "static"));
  EXPECT_LE(moving("surface", "0.1"), moving("camera_space_reset", "0.1"));
  // The estimation side is the calibrated rig file, and the stage was handed the
  // tracker's poses: within the paper's 0.5 mm target (section 4.2), not the truth
  // (an estimate from noisy IR images is never exact to a micron).
  EXPECT_EQ(r.out.find("\"rig\": \"perfect"), std::string::npos) << r.out;
  std::size_t at = 0;
  int poses = 0;
  while ((at = r.out.find("\"marker_error_mm\": ", at)) != std::string::npos) {
    const double e = std::strtod(r.out.c_str() + at + 19, nullptr);
    EXPECT_GT(e, 0.001);
    EXPECT_LT(e, 0.5);
    ++poses, ++at;
  }
  EXPECT_EQ(poses, 6);  // per appearance: standing, and after the move

  const std::vector<Case> cases = read_cases(r.out, "cases", "ablations");
  ASSERT_EQ(cases.size(), 6u) << r.out;
  std::map<std::string, std::map<std::string, const Case*>> by;
  for (const auto& c : cases) {
    ASSERT_EQ(c.errors.size(), 4u) << c.appearance << " " << c.method;
    for (const auto& e : c.errors) {
      ASSERT_EQ(e.size(), 3u);
      for (const double v : e) EXPECT_TRUE(v >= 0 && v <= 255) << c.appearance << " " << c.method << ": " << v;
    }
    by[c.appearance][c.method] = &c;
  }
  for (const char* appearance : {"naive", "smoothing", "covering"}) {
    SCOPED_TRACE(appearance);
    ASSERT_TRUE(by[appearance].count("previous") == 1 && by[appearance].count("proposed") == 1);
    const Case& previous = *by[appearance]["previous"];
    const Case& proposed = *by[appearance]["proposed"];
    // Section 4.3: the proposed method's first iteration at most half the previous
    // method's, and its second within 10 % of its last (the loop has converged).
    EXPECT_LE(mean3(proposed.errors[0]), 0.5 * mean3(previous.errors[0]));
    EXPECT_LE(mean3(proposed.errors[1]), 1.1 * mean3(proposed.errors[3]));
    // Compensation brings the colour closer: the proposed method's converged
    // CIEDE2000 over the object is below the previous method's first iteration
    // (which projects about the uncompensated target), PSNR above it, SSIM in (0, 1].
    const double de_last = metric(r.out, appearance, "proposed", 3, "object", "delta_e00");
    const double de_previous = metric(r.out, appearance, "previous", 0, "object", "delta_e00");
    EXPECT_GT(de_last, 0);
    EXPECT_LT(de_last, de_previous);
    EXPECT_GT(metric(r.out, appearance, "proposed", 3, "object", "psnr_db"),
              metric(r.out, appearance, "previous", 0, "object", "psnr_db"));
    const double ssim = metric(r.out, appearance, "proposed", 3, "markers", "ssim");
    EXPECT_GT(ssim, 0);
    EXPECT_LE(ssim, 1);
  }
  // Eq. (5) alone and the other ablations are there too, apart from the cases.
  const std::vector<Case> ablations = read_cases(r.out, "ablations", "targets");
  EXPECT_EQ(ablations.size(), 9u);
  for (const auto& c : ablations) EXPECT_TRUE(c.method != "previous" && c.method != "proposed") << c.method;
  EXPECT_NE(r.out.find("\"targets\": [{\"appearance\": \"naive\""), std::string::npos);

  for (const char* name :
       {"fig12.png", "error_per_iteration.png", "target.png", "naive_proposed_iter01.png",
        "covering_previous_iter01.png", "naive_proposed_iter04.png", "smoothing_uncompensated.png"}) {
    auto image = image::read_image((dir_ / name).string());
    ASSERT_TRUE(image.is_ok()) << name << ": " << image.status().c_str();
    EXPECT_GT(image->cols, 300) << name;
  }
  // Fig. 12: a labelled row of 300-pixel cells per appearance, five cells a row
  // (target, uncompensated, each method's first iteration, proposed's last).
  auto fig = image::read_image((dir_ / "fig12.png").string());
  ASSERT_TRUE(fig.is_ok());
  EXPECT_EQ(fig->rows, 3 * (300 + 26));
  EXPECT_GT(fig->cols, 5 * 150);
}

TEST_F(EvalCompensationCli, RefusesBadArguments) {
  for (const char* args : {"--iterations 1", "--distance 50", "--rig /nonexistent/rig.yaml", "--no-such-flag 3"}) {
    const auto r = testing::run_fabmark(std::string("eval compensation --out ") + dir_.string() + " " + args);
    EXPECT_EQ(r.status, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find("fabmark eval compensation:"), std::string::npos) << args << ": " << r.out;
  }
}

}  // namespace
}  // namespace fabmark
