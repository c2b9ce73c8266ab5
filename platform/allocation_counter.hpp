// SPDX-License-Identifier: MIT
// Counts heap allocations made by the whole process (operator new in every form,
// and malloc/calloc/realloc/memalign, including those inside shared libraries such
// as OpenCV) while counting is on. The definitions live in allocation_counter.cpp,
// which must be linked into the executable (fabmark_allocation_counter); under
// ASan/TSan the sanitizer owns malloc, so only operator new is counted there.
#pragma once

#include <cstdint>

namespace fabmark {

namespace detail {
// This thread's exemption depth (in fabmark_platform, so any library may exempt
// itself whether or not the executable links the counter).
int& allocation_exempt_depth() noexcept;
}  // namespace detail

class AllocationCounter {
 public:
  // Starts a steady-state window: counts from zero.
  static void start() noexcept;
  // Stops and returns the allocations seen since start().
  static std::uint64_t stop() noexcept;
  [[nodiscard]] static bool counts_malloc() noexcept;

  // Allocations made while one is alive on this thread are not counted: for
  // stand-ins of hardware (the virtual rig renders what a sensor would DMA into a
  // buffer; its work is not the appliance's).
  class Exempt {
   public:
    Exempt() noexcept { ++detail::allocation_exempt_depth(); }
    ~Exempt() { --detail::allocation_exempt_depth(); }
    Exempt(const Exempt&) = delete;
    Exempt& operator=(const Exempt&) = delete;
  };
};

}  // namespace fabmark
