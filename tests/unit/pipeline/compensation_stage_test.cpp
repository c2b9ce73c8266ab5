// SPDX-License-Identifier: MIT
// The appliance's compensation stage on the paper rig, closed through the virtual
// rig's RGB camera: the projector frame it writes (XRGB8888) is captured and
// handed back, as the loop does. Checks that the loop converges through the stage,
// that the printed prior reaches the compensator (a lower first error than
// without a layout), black on a neutral frame, and no heap allocation in project()
// and observe() once running (this binary counts them).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "app/geometry/primitives.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/allocation_counter.hpp"
#include "tests/unit/compensation/synthetic_rig.hpp"

namespace fabmark::pipeline {
namespace {

struct Bench {
  rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  compensation::PixelMap map = compensation::testing::geometric_map(rig);
  compensation::ColourMixing mixing = compensation::testing::plane_mixing(rig);
  geometry::TriangleMesh cone = geometry::make_cone();
  markers::MarkerLayout layout = sim::cone_test_layout(cone);
  geometry::RigidTransform model_to_left;
  sim::SurfaceBuffer surface;

  Bench() {
    // The cone upright in front of the RGB camera at 700 mm, looked down on a
    // little (as `fabmark eval compensation` places it).
    Eigen::Matrix3d up;
    up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0)) * up;
    const geometry::RigidTransform model_to_rgb{R, Eigen::Vector3d(0, 0, 700) - R * Eigen::Vector3d(0, 0, 50)};
    model_to_left = rig.rgb_from_left.inverse() * model_to_rgb;
    sim::VirtualRig vr(rig, sim::SceneObject(cone, layout, markers::Appearance::naive));
    vr.set_pose(model_to_left);
    surface = vr.surface(sim::CameraId::rgb);
  }

  CompensationStageConfig config(bool printed) const {
    CompensationStageConfig c;
    c.rgb = rig.rgb;
    c.rgb_from_left = rig.rgb_from_left;
    c.options.method = compensation::Method::proposed;
    c.options.foreshortening = true;
    if (printed) {
      c.layout = layout;
      c.appearance = markers::Appearance::naive;
    }
    return c;
  }

  PoseSample pose() const {
    PoseSample p;
    p.state = TrackState::tracking;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) p.R[3 * i + j] = model_to_left.R(i, j);
      p.t[i] = model_to_left.t(i);
    }
    return p;
  }
};

const Bench& bench() {
  static const Bench b;
  return b;
}

// Projects, captures what the projector showed, observes: `frames` times. Returns
// the stage's error after each frame; `allocations` counts those of the stage
// from the second frame on (the virtual camera's own work is exempt).
std::vector<double> run_loop(CompensationStage& stage, int frames, std::uint64_t* allocations) {
  const Bench& b = bench();
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4));
  const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
  cv::Mat projector(ph, pw, CV_8UC3), capture(b.rig.rgb.height, b.rig.rgb.width, CV_8UC3);
  auto camera = *sim::RgbCapture::create(b.rig, 9);
  std::vector<double> errors;
  errors.reserve(static_cast<std::size_t>(frames));  // the test's own bookkeeping allocates nothing either
  for (int t = 0; t < frames; ++t) {
    if (t == 1) AllocationCounter::start();
    stage.project(b.pose(), false, back);
    {
      const AllocationCounter::Exempt exempt;  // the virtual camera stands in for hardware
      // XRGB8888 (B, G, R, X in memory) -> RGB by hand: cv::cvtColor may run on
      // OpenCV's worker threads, whose allocations this thread's exemption misses.
      for (int i = 0; i < pw * ph; ++i) {
        auto* o = projector.ptr<std::uint8_t>() + 3 * i;
        const auto* s = reinterpret_cast<const std::uint8_t*>(xrgb.data()) + 4 * i;
        o[0] = s[2], o[1] = s[1], o[2] = s[0];
      }
      sim::RgbCaptureStats cs;
      EXPECT_TRUE(camera.capture(b.surface, Eigen::Vector3f(0.95f, 0.93f, 0.9f), projector, capture, cs).is_ok());
    }
    const hal::FrameView view{
        std::span<const std::byte>(reinterpret_cast<const std::byte*>(capture.data), capture.total() * 3),
        capture.cols,
        capture.rows,
        3 * capture.cols,
        hal::PixelFormat::rgb24,
        0,
        static_cast<std::uint32_t>(t),
        0};
    stage.observe(view);
    errors.push_back(stage.last_error());
  }
  if (allocations != nullptr) *allocations = AllocationCounter::stop();
  return errors;
}

TEST(CompensationStage, ConvergesThroughTheStageWithThePrintedPriorAndAllocatesNothing) {
  const Bench& b = bench();
  auto printed = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(printed.is_ok()) << printed.status().c_str();
  std::uint64_t allocations = 1;
  const std::vector<double> e = run_loop(**printed, 6, &allocations);
  auto blank = CompensationStage::create(b.cone, b.map, b.mixing, b.config(false));
  ASSERT_TRUE(blank.is_ok());
  const std::vector<double> e0 = run_loop(**blank, 2, nullptr);
  std::printf("error per frame, printed prior:");
  for (double v : e) std::printf(" %.2f", v);
  std::printf("; no layout: %.2f %.2f\n", e0[0], e0[1]);
  // Uncompensated the cone is 40-50 levels off; `fabmark eval compensation` (the
  // same pose, calibrated through Gray code instead of the geometric map) gives
  // 8.54, 3.57 ... 3.37 for the proposed method on the naive cone.
  EXPECT_LT(e[0], 10.0);
  EXPECT_LT(e[1], 4.2);
  EXPECT_LT(e.back(), 3.8);
  EXPECT_LT(e[0], e0[0] - 1.0);  // the layout's markers reached A(0)
  EXPECT_EQ(allocations, 0u);
}

TEST(CompensationStage, NeutralFrameIsBlack) {
  const Bench& b = bench();
  auto stage = CompensationStage::create(b.cone, b.map, b.mixing, b.config(true));
  ASSERT_TRUE(stage.is_ok());
  const int pw = b.rig.projector.width, ph = b.rig.projector.height;
  std::vector<std::byte> xrgb(static_cast<std::size_t>(pw * ph * 4), std::byte{0x55});
  const hal::BackBuffer back{xrgb, pw, ph, 4 * pw, 0};
  (*stage)->project(b.pose(), false, back);
  std::size_t lit = 0;
  for (std::size_t i = 0; i < xrgb.size(); i += 4) lit += (xrgb[i] != std::byte{0}) ? 1 : 0;
  EXPECT_GT(lit, 50000u);  // the cone is lit
  (*stage)->project(b.pose(), true, back);
  for (std::size_t i = 0; i < xrgb.size(); ++i) ASSERT_EQ(xrgb[i], std::byte{0}) << "byte " << i;
}

}  // namespace
}  // namespace fabmark::pipeline
