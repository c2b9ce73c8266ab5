// SPDX-License-Identifier: MIT
#include "platform/log.hpp"

#include <cstdarg>

#include "platform/clock.hpp"

namespace fabmark {
namespace {
const char* level_name(LogLevel level) {
  switch (level) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
  }
  return "?";
}
}  // namespace

Log::Log(std::FILE* sink, LogLevel threshold) noexcept : sink_(sink), threshold_(threshold) {
  for (std::size_t i = 0; i < kCapacity; ++i) records_[i].sequence.store(i, std::memory_order_relaxed);
}

void Log::write(LogLevel level, const char* format, ...) noexcept {
  if (level < threshold_.load(std::memory_order_relaxed)) return;
  std::uint64_t pos = enqueue_pos_.load(std::memory_order_relaxed);
  Record* slot = nullptr;
  for (;;) {
    Record& r = records_[pos & (kCapacity - 1)];
    const std::uint64_t seq = r.sequence.load(std::memory_order_acquire);
    const auto diff = static_cast<std::int64_t>(seq - pos);
    if (diff == 0) {
      if (enqueue_pos_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
        slot = &r;
        break;
      }
    } else if (diff < 0) {
      dropped_.fetch_add(1, std::memory_order_relaxed);  // full: never wait
      return;
    } else {
      pos = enqueue_pos_.load(std::memory_order_relaxed);
    }
  }
  slot->level = level;
  slot->time_ns = monotonic_now_ns();
  va_list args;
  va_start(args, format);
  std::vsnprintf(slot->text, kTextCapacity, format, args);
  va_end(args);
  slot->sequence.store(pos + 1, std::memory_order_release);
}

std::size_t Log::drain() noexcept {
  std::size_t written = 0;
  for (;;) {
    const std::uint64_t pos = dequeue_pos_.load(std::memory_order_relaxed);
    Record& r = records_[pos & (kCapacity - 1)];
    if (r.sequence.load(std::memory_order_acquire) != pos + 1) break;
    dequeue_pos_.store(pos + 1, std::memory_order_relaxed);
    if (sink_ != nullptr) {
      std::fprintf(sink_, "[%10.3f] %s: %s\n", static_cast<double>(r.time_ns) * 1e-9, level_name(r.level), r.text);
    }
    r.sequence.store(pos + kCapacity, std::memory_order_release);
    ++written;
  }
  if (sink_ != nullptr && written > 0) std::fflush(sink_);
  return written;
}

}  // namespace fabmark
