// SPDX-License-Identifier: MIT
// The smoothing blur is the largest the detector still finds (paper 3.2.1): the
// chosen step passes, the next one fails.
#include <gtest/gtest.h>

#include <cstdio>

#include "app/fabrication/smoothing_design.hpp"

namespace fabmark::fabrication {
namespace {

TEST(SmoothingDesign, ChoosesTheLargestBlurStillDetected) {
  SmoothingDesignConfig c;
  // The virtual rig's IR camera (f = 1800 px), cropped to 640 x 480 around its
  // axis: the row of three tilted markers fits, at the same pixels per mm.
  c.camera.fx = c.camera.fy = 1800;
  c.camera.width = 640;
  c.camera.height = 480;
  c.camera.cx = 319.5;
  c.camera.cy = 239.5;
  c.noise_seeds = 1;
  auto d = design_smoothing(12, c);
  ASSERT_TRUE(d.is_ok()) << d.status().c_str();
  for (const auto& t : d->trials)
    std::printf("sigma %.2f s: %d/%d found, max error %.3f px\n", t.sigma_s, t.found, t.views, t.max_error_px);
  ASSERT_TRUE(d->detectable);
  ASSERT_GE(d->trials.size(), 2u);
  // Every trial up to the choice passed; the one after it failed.
  for (const auto& t : d->trials) {
    const bool passed = t.found == t.views && t.max_error_px <= c.max_error_px;
    EXPECT_EQ(passed, t.sigma_s <= d->sigma_s + 1e-9) << "sigma " << t.sigma_s;
  }
  EXPECT_GT(d->sigma_s, 0.0);
}

}  // namespace
}  // namespace fabmark::fabrication
