// SPDX-License-Identifier: MIT
#include "platform/allocation_counter.hpp"

namespace fabmark::detail {

int& allocation_exempt_depth() noexcept {
  // Constant-initialised thread_local: using it never allocates.
  thread_local int depth = 0;
  return depth;
}

}  // namespace fabmark::detail
