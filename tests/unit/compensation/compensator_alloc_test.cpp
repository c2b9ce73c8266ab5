// SPDX-License-Identifier: MIT
// Proof that a compensation step allocates nothing: this binary replaces the global
// operator new with a counting one, and a full-frame step must leave the count alone.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "app/compensation/compensator.hpp"
#include "app/compensation/target_appearance.hpp"
#include "synthetic_rig.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace fabmark::compensation {
namespace {

TEST(CompensatorAllocation, StepAllocatesNothing) {
  const auto rig = testing::synthetic_rig();
  const PixelMap map = testing::geometric_map(rig);
  ColourMixing mixing;
  mixing.width = rig.rgb.width;
  mixing.height = rig.rgb.height;
  mixing.plane_distance_mm = 1000;
  const auto n = static_cast<std::size_t>(mixing.width * mixing.height);
  mixing.V.assign(n, rig.radiometry.V.cast<float>());
  mixing.E.assign(n, rig.radiometry.E.cast<float>());
  mixing.distance_mm.assign(n, 1000.f);
  mixing.valid.assign(n, 1);
  auto c = Compensator::create(map, mixing, CompensatorOptions{});
  ASSERT_TRUE(c.is_ok());
  ReflectanceAtlas atlas(20);

  cv::Mat target(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(90, 120, 60));
  cv::Mat capture(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(80, 130, 250));
  cv::Mat distance(rig.rgb.height, rig.rgb.width, CV_32F, cv::Scalar(700.f));
  cv::Mat keys(rig.rgb.height, rig.rgb.width, CV_32S);
  for (int i = 0; i < keys.rows * keys.cols; ++i) keys.ptr<std::int32_t>()[i] = 1 + i;
  cv::Mat out = cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3);
  // The optional inputs the appliance passes too: row spans and the printed prior.
  cv::Mat prior(rig.rgb.height, rig.rgb.width, CV_32F, cv::Scalar(0.6f));
  std::vector<ColumnSpan> rows(static_cast<std::size_t>(rig.projector.height));
  const cv::Rect roi = surface_roi(distance, map.projector_of_camera, map.projector_width, rows);
  StepStats stats;
  for (int with_atlas = 0; with_atlas < 2; ++with_atlas) {
    c->set_atlas(with_atlas != 0 ? &atlas : nullptr);
    const long before = g_allocations.load();
    for (int t = 0; t < 3; ++t) {
      const CompensationFrame f{t == 0 ? cv::Mat() : capture, target,    distance, keys,
                                cv::Rect(100, 50, 900, 600),  cv::Mat(), {},       {}};
      ASSERT_TRUE(c->step(f, out, stats).is_ok());
    }
    const CompensationFrame full{capture, target, distance, keys, cv::Rect(), cv::Mat(), {}, {}};
    ASSERT_TRUE(c->step(full, out, stats).is_ok());
    const CompensationFrame appliance{capture, target, distance, keys, roi, cv::Mat(), rows, prior};
    ASSERT_TRUE(c->step(appliance, out, stats).is_ok());
    // surface_roi() itself, as the appliance calls it every frame.
    (void)surface_roi(distance, map.projector_of_camera, map.projector_width, rows);
    EXPECT_EQ(g_allocations.load() - before, 0) << "atlas " << with_atlas;
    EXPECT_GT(stats.lit, 900000);
  }
  // The counter is live: a vector allocates.
  const long before = g_allocations.load();
  std::vector<int> v(10);
  EXPECT_GT(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace fabmark::compensation
