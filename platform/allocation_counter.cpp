// SPDX-License-Identifier: MIT
#include "platform/allocation_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FABMARK_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define FABMARK_COUNT_MALLOC 0
#endif
#endif
#ifndef FABMARK_COUNT_MALLOC
#define FABMARK_COUNT_MALLOC 1
#endif

namespace {
// Process-wide by nature: the allocator is process-wide. Plain atomics, no
// constructors, so they are usable before main and from any thread.
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_count{0};

inline void note() noexcept {
  if (g_counting.load(std::memory_order_relaxed) && fabmark::detail::allocation_exempt_depth() == 0) {
    g_count.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

namespace fabmark {
void AllocationCounter::start() noexcept {
  g_count.store(0, std::memory_order_relaxed);
  g_counting.store(true, std::memory_order_seq_cst);
}
std::uint64_t AllocationCounter::stop() noexcept {
  g_counting.store(false, std::memory_order_seq_cst);
  return g_count.load(std::memory_order_relaxed);
}
bool AllocationCounter::counts_malloc() noexcept { return FABMARK_COUNT_MALLOC != 0; }

}  // namespace fabmark

#if FABMARK_COUNT_MALLOC
// glibc's own entry points: defining malloc in the executable interposes it for
// every shared library, and these reach the real allocator.
// NOLINTBEGIN(bugprone-reserved-identifier): these are glibc's names, not ours.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
// NOLINTEND(bugprone-reserved-identifier)

void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#endif

// operator new in all its forms (counted even where malloc is the sanitizer's).
void* operator new(std::size_t n) {
  note();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  void* p = nullptr;
  if (posix_memalign(&p, static_cast<std::size_t>(a), n == 0 ? 1 : n) != 0) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) {
  note();
  void* p = nullptr;
  if (posix_memalign(&p, static_cast<std::size_t>(a), n == 0 ? 1 : n) != 0) throw std::bad_alloc();
  return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
