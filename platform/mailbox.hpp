// SPDX-License-Identifier: MIT
// Latest-value mailbox between real-time tasks (a queue of size one, as PX4's uORB
// topics): a late reader gets the newest value, never a backlog. One writer, any
// number of readers; a seqlock, so neither side blocks or allocates. T must be
// trivially copyable (a pose, a small status).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace fabmark {

template <typename T>
class Mailbox {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  void publish(const T& value) noexcept {
    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    std::memcpy(static_cast<void*>(&storage_), &value, sizeof(T));
    sequence_.store(s + 2, std::memory_order_release);
  }

  // False if nothing was ever published. `version` increases with each publish.
  bool read(T& out, std::uint64_t* version = nullptr) const noexcept {
    for (;;) {
      const std::uint64_t s0 = sequence_.load(std::memory_order_acquire);
      if (s0 == 0) return false;
      if (s0 & 1) continue;  // writer mid-copy; it finishes within a memcpy
      std::memcpy(&out, static_cast<const void*>(&storage_), sizeof(T));
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == s0) {
        if (version != nullptr) *version = s0 / 2;
        return true;
      }
    }
  }

 private:
  std::atomic<std::uint64_t> sequence_{0};
  T storage_{};
};

}  // namespace fabmark
