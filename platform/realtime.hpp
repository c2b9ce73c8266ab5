// SPDX-License-Identifier: MIT
// Real-time set-up of the calling thread and the process: SCHED_FIFO at a
// configured priority when permitted (otherwise normal priority, reported once),
// CPU affinity, mlockall so no page fault stalls a frame, and a pre-faulted stack.
#pragma once

#include <string>

#include "platform/status.hpp"

namespace fabmark {

struct RealtimeConfig {
  int priority = 50;        // SCHED_FIFO 1..99; 0 = leave the scheduler alone
  int cpu = -1;             // pin to this CPU; -1 = any
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t stack_prefault_bytes = 256 * 1024;
};

struct RealtimeReport {
  bool fifo = false;
  bool pinned = false;
  bool locked = false;
  char note[160] = {};  // what could not be done, for the log (once)
};

RealtimeReport make_current_thread_realtime(const RealtimeConfig& config) noexcept;

}  // namespace fabmark
