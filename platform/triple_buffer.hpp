// SPDX-License-Identifier: MIT
// Latest-value exchange of a large value between one writer and one reader, with
// neither side blocking, copying under a lock or allocating: three slots, the
// writer fills its own and swaps it with the shared middle one; the reader swaps
// the middle one with its own when the writer marked it fresh. Where Mailbox copies
// a small value word by word (and a reader may retry), this hands over whole slots,
// so a 100 KiB thumbnail costs the writer one atomic exchange.
//
// One writer thread and one reader thread at a time (readers take a lock among
// themselves if there are several; the writer never does).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

namespace fabmark {

template <typename T>
class TripleBuffer {
 public:
  TripleBuffer() : slots_(std::make_unique<std::array<T, 3>>()) {}

  // Writer: the slot to fill (its own; the reader never sees it until publish()).
  T& back() noexcept { return (*slots_)[back_]; }
  // Writer: hands the filled slot over; the next back() is another slot.
  void publish() noexcept {
    back_ = static_cast<std::uint8_t>(
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex);
  }

  // Reader: the newest published value, or nullptr if none was ever published. The
  // pointer stays valid and unchanged until the reader's next take().
  const T* take() noexcept {
    if ((middle_.load(std::memory_order_acquire) & kFresh) != 0) {
      front_ = static_cast<std::uint8_t>(middle_.exchange(front_, std::memory_order_acq_rel) & kIndex);
      have_ = true;
    }
    return have_ ? &(*slots_)[front_] : nullptr;
  }

 private:
  static constexpr std::uint8_t kIndex = 3;
  static constexpr std::uint8_t kFresh = 4;
  std::unique_ptr<std::array<T, 3>> slots_;  // on the heap: T may be large
  std::uint8_t back_ = 0;                    // the writer's only
  std::uint8_t front_ = 2;                   // the reader's only
  bool have_ = false;                        // the reader's only
  std::atomic<std::uint8_t> middle_{1};
};

}  // namespace fabmark
