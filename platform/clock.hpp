// SPDX-License-Identifier: MIT
// Monotonic time in nanoseconds: the one clock of frames, strobes, vblanks and
// deadlines (CLOCK_MONOTONIC, the clock V4L2 and DRM stamp their events with).
#pragma once

#include <cstdint>
#include <ctime>

namespace fabmark {

using MonoNs = std::int64_t;

inline MonoNs monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);  // cannot fail for CLOCK_MONOTONIC on Linux
  return static_cast<MonoNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

constexpr MonoNs ms_to_ns(double ms) noexcept { return static_cast<MonoNs>(ms * 1e6); }
constexpr double ns_to_ms(MonoNs ns) noexcept { return static_cast<double>(ns) * 1e-6; }

}  // namespace fabmark
