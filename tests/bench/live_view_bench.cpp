// SPDX-License-Identifier: MIT
// What the control page's thumbnails cost the frame path: LiveView's point-sampled
// copy of a 1280 x 800 XRGB8888 projector frame (the virtual rig's projector) and
// of a 1280 x 800 8-bit IR frame, against the peer a copy would otherwise be: the
// whole frame memcpy'd out for another thread to shrink. Read as ratios of the
// times in one run (README, "The control page").
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstring>
#include <vector>

#include "app/pipeline/live_view.hpp"

namespace {

constexpr int kWidth = 1280, kHeight = 800;

std::vector<std::byte> frame_bytes(int bytes_per_pixel) {
  std::vector<std::byte> b(static_cast<std::size_t>(kWidth) * kHeight * static_cast<std::size_t>(bytes_per_pixel));
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::byte(i * 31 % 251);
  return b;
}

void BM_ProjectorThumbnail(benchmark::State& state) {
  auto pixels = frame_bytes(4);
  const fabmark::hal::BackBuffer buffer{pixels, kWidth, kHeight, 4 * kWidth, 0};
  fabmark::pipeline::LiveView view(0.0);  // due at every call
  std::uint64_t frame = 0;
  for (auto _ : state) {
    ++frame;
    view.offer_projector(buffer, frame, static_cast<fabmark::MonoNs>(frame));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ProjectorThumbnail)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_IrThumbnail(benchmark::State& state) {
  auto pixels = frame_bytes(1);
  fabmark::hal::FrameView f;
  f.pixels = pixels;
  f.width = kWidth;
  f.height = kHeight;
  f.stride = kWidth;
  f.slot = 0;
  fabmark::pipeline::LiveView view(0.0);
  std::uint64_t frame = 0;
  for (auto _ : state) {
    ++frame;
    view.offer_ir(f, frame, static_cast<fabmark::MonoNs>(frame));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_IrThumbnail)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

// The peer: the projector frame copied whole (4 MB).
void BM_WholeProjectorFrameCopy(benchmark::State& state) {
  auto pixels = frame_bytes(4);
  std::vector<std::byte> copy(pixels.size());
  for (auto _ : state) {
    std::memcpy(copy.data(), pixels.data(), pixels.size());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_WholeProjectorFrameCopy)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
