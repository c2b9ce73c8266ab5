// SPDX-License-Identifier: MIT
#include "platform/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fabmark {
namespace {

// Touch the stack so its pages are resident before the first frame.
[[gnu::noinline]] void prefault_stack(std::size_t bytes) noexcept {
  constexpr std::size_t kChunk = 4096;
  unsigned char buffer[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 64) buffer[i] = 0;
  // Keep the writes: the compiler may not prove nobody reads the buffer.
  asm volatile("" : : "r"(buffer) : "memory");
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
}

void append(char* note, std::size_t cap, const char* text) {
  const std::size_t n = std::strlen(note);
  std::snprintf(note + n, cap - n, "%s%s", n ? "; " : "", text);
}

}  // namespace

RealtimeReport make_current_thread_realtime(const RealtimeConfig& config) noexcept {
  RealtimeReport r;
  char buf[96];
  if (config.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.locked = true;
    } else {
      std::snprintf(buf, sizeof buf, "mlockall: %s (raise RLIMIT_MEMLOCK or run as root)", std::strerror(errno));
      append(r.note, sizeof r.note, buf);
    }
  }
  if (config.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config.cpu, &set);
    const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (e == 0) {
      r.pinned = true;
    } else {
      std::snprintf(buf, sizeof buf, "affinity to CPU %d: %s", config.cpu, std::strerror(e));
      append(r.note, sizeof r.note, buf);
    }
  }
  if (config.priority > 0) {
    sched_param p{};
    p.sched_priority = config.priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (e == 0) {
      r.fifo = true;
    } else {
      std::snprintf(buf, sizeof buf, "SCHED_FIFO %d: %s, running at normal priority", config.priority,
                    std::strerror(e));
      append(r.note, sizeof r.note, buf);
    }
  }
  prefault_stack(config.stack_prefault_bytes);
  return r;
}

}  // namespace fabmark
