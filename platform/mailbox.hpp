// SPDX-License-Identifier: MIT
// Latest-value mailbox between real-time tasks (a queue of size one, as PX4's uORB
// topics): a late reader gets the newest value, never a backlog. One writer, any
// number of readers; a seqlock, so neither side blocks or allocates. T must be
// trivially copyable (a pose, a small status). The payload is stored as relaxed
// atomic words so a reader racing the writer is well-defined (and TSan-clean);
// the sequence check discards such a read.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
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
    std::uint64_t words[kWords] = {};
    std::memcpy(words, &value, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) storage_[i].store(words[i], std::memory_order_relaxed);
    sequence_.store(s + 2, std::memory_order_release);
  }

  // False if nothing was ever published. `version` increases with each publish.
  bool read(T& out, std::uint64_t* version = nullptr) const noexcept {
    for (;;) {
      const std::uint64_t s0 = sequence_.load(std::memory_order_acquire);
      if (s0 == 0) return false;
      if (s0 & 1) continue;  // writer mid-copy; it finishes within a memcpy
      std::uint64_t words[kWords];
      for (std::size_t i = 0; i < kWords; ++i) words[i] = storage_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == s0) {
        std::memcpy(&out, words, sizeof(T));
        if (version != nullptr) *version = s0 / 2;
        return true;
      }
    }
  }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> storage_{};
};

}  // namespace fabmark
