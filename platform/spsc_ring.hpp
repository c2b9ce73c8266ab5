// SPDX-License-Identifier: MIT
// Lock-free single-producer single-consumer ring with capacity in the type (a power
// of two). Head and tail live on separate cache lines and each side keeps a cached
// copy of the other's index, so in the common case a push or pop touches no line
// the other thread writes. Acquire/release only where an index is published.
// Items are moved in and out of preallocated storage: nothing is allocated.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <optional>
#include <type_traits>

namespace fabmark {

template <typename T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_nothrow_move_assignable_v<T> && std::is_default_constructible_v<T>);

 public:
  static constexpr std::size_t capacity() noexcept { return N; }

  // Producer side. False when full (the caller decides: drop, or pop_oldest first).
  bool push(T value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == N) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == N) return false;
    }
    slots_[head & (N - 1)] = std::move(value);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side.
  std::optional<T> pop() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return std::nullopt;
    }
    T value = std::move(slots_[tail & (N - 1)]);
    tail_.store(tail + 1, std::memory_order_release);
    return value;
  }

  // Consumer side: drains to the newest item (drop-oldest for a late consumer);
  // `dropped` counts the skipped ones.
  std::optional<T> pop_latest(std::size_t& dropped) noexcept {
    std::optional<T> last;
    dropped = 0;
    while (auto v = pop()) {
      if (last) ++dropped;
      last = std::move(v);
    }
    return last;
  }

  [[nodiscard]] std::size_t size_approx() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  [[nodiscard]] bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  static constexpr std::size_t kLine = 64;
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the producer
  std::size_t tail_cache_ = 0;                       // producer's view of tail
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the consumer
  std::size_t head_cache_ = 0;                       // consumer's view of head
  alignas(kLine) std::array<T, N> slots_{};
};

}  // namespace fabmark
