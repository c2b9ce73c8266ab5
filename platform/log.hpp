// SPDX-License-Identifier: MIT
// A log that real-time threads may call: the caller formats into a fixed slot of a
// bounded lock-free queue and returns; it never allocates, locks or writes to a
// file. A consumer (the main thread, or a low-priority drain thread) writes the
// records out. When the queue is full the record is dropped and counted, because
// a real-time caller must never wait for the console.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace fabmark {

enum class LogLevel : std::uint8_t { debug, info, warning, error };

class Log {
 public:
  static constexpr std::size_t kCapacity = 256;  // records in flight; power of two
  static constexpr std::size_t kTextCapacity = 200;

  explicit Log(std::FILE* sink = stderr, LogLevel threshold = LogLevel::info) noexcept;
  Log(const Log&) = delete;
  Log& operator=(const Log&) = delete;

  // Safe from any thread, including real-time ones (multi-producer).
  [[gnu::format(printf, 3, 4)]] void write(LogLevel level, const char* format, ...) noexcept;

  // Writes queued records to the sink; call from one non-real-time thread.
  // Returns the number of records written.
  std::size_t drain() noexcept;

  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  void set_threshold(LogLevel level) noexcept { threshold_.store(level, std::memory_order_relaxed); }

 private:
  struct Record {
    std::atomic<std::uint64_t> sequence{0};
    LogLevel level = LogLevel::info;
    std::int64_t time_ns = 0;
    char text[kTextCapacity] = {};
  };

  std::FILE* sink_;
  std::atomic<LogLevel> threshold_;
  // Bounded MPMC sequence queue (each slot's sequence number says whose turn it is).
  std::array<Record, kCapacity> records_;
  alignas(64) std::atomic<std::uint64_t> enqueue_pos_{0};
  alignas(64) std::atomic<std::uint64_t> dequeue_pos_{0};
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace fabmark
