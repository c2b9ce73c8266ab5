// SPDX-License-Identifier: MIT
// Counts heap allocations made by the whole process (operator new in every form,
// and malloc/calloc/realloc/memalign, including those inside shared libraries such
// as OpenCV) while counting is on. The definitions live in allocation_counter.cpp,
// which must be linked into the executable (fabmark_allocation_counter); under
// ASan/TSan the sanitizer owns malloc, so only operator new is counted there.
#pragma once

#include <cstdint>

namespace fabmark {

class AllocationCounter {
 public:
  // Starts a steady-state window: counts from zero.
  static void start() noexcept;
  // Stops and returns the allocations seen since start().
  static std::uint64_t stop() noexcept;
  [[nodiscard]] static bool counts_malloc() noexcept;
};

}  // namespace fabmark
