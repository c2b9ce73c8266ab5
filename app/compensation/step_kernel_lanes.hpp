// SPDX-License-Identifier: MIT
// The step kernel's lane arithmetic (step_kernel.hpp), included by each file that
// compiles it for an instruction set: everything here has internal linkage, so the
// AVX2 file's copies never stand in for the baseline file's.
#pragma once

#include <cstring>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "app/compensation/step_kernel.hpp"

namespace fabmark::compensation::kernel {
namespace {  // NOLINT(google-build-namespaces): one private copy per instruction set

// N lanes of each element type. Comparisons give int32 lane masks (-1 / 0) and
// `mask ? a : b` selects per lane.
template <int N>
struct Lanes {
  typedef float F __attribute__((vector_size(4 * N)));
  typedef std::int32_t I __attribute__((vector_size(4 * N)));
  typedef std::uint32_t U __attribute__((vector_size(4 * N)));
  typedef std::int16_t S __attribute__((vector_size(2 * N)));
  typedef std::uint16_t H __attribute__((vector_size(2 * N)));
};

template <class V, class T>
[[gnu::always_inline]] inline V load(const T* p) noexcept {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V, class T>
[[gnu::always_inline]] inline void store(T* p, const V& v) noexcept {
  std::memcpy(p, &v, sizeof v);
}
template <class To, class From>
[[gnu::always_inline]] inline To cvt(const From& v) noexcept {
  return __builtin_convertvector(v, To);
}
// The same comparisons as std::max and std::clamp, so NaN and ties behave alike.
template <class F>
[[gnu::always_inline]] inline F vmax(F a, F b) noexcept {
  return a < b ? b : a;
}
template <class F>
[[gnu::always_inline]] inline F vclamp(F v, F lo, F hi) noexcept {
  return v < lo ? lo : (hi < v ? hi : v);
}

// 16-bit lanes widened to float. GCC lowers the 8-lane conversion to two halves;
// with AVX2 one widening load (vpmovsxwd / vpmovzxwd) does it. Exact either way.
template <int N>
[[gnu::always_inline]] inline typename Lanes<N>::F widen(const std::int16_t* p) noexcept {
#if defined(__AVX2__)
  if constexpr (N == 8) {
    const __m256i v = _mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    return cvt<typename Lanes<N>::F>(typename Lanes<N>::I(v));  // same 32 bytes, as 8 int32
  }
#endif
  return cvt<typename Lanes<N>::F>(cvt<typename Lanes<N>::I>(load<typename Lanes<N>::S>(p)));
}
template <int N>
[[gnu::always_inline]] inline typename Lanes<N>::F widen(const std::uint16_t* p) noexcept {
#if defined(__AVX2__)
  if constexpr (N == 8) {
    const __m256i v = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    return cvt<typename Lanes<N>::F>(typename Lanes<N>::I(v));  // same 32 bytes, as 8 int32
  }
#endif
  return cvt<typename Lanes<N>::F>(cvt<typename Lanes<N>::I>(load<typename Lanes<N>::H>(p)));
}

// True if any lane of a mask is set.
template <class I>
[[gnu::always_inline]] inline bool any(const I& mask) noexcept {
  std::uint32_t words[sizeof(I) / 4];
  std::memcpy(words, &mask, sizeof words);
  std::uint32_t all = 0;
  for (const std::uint32_t w : words) all |= w;
  return all != 0;
}

template <int N>
struct Acc {  // per-lane counts, as negated masks
  typename Lanes<N>::I lit{}, clamped{}, saturated{}, reset{};
  void add_to(Counts& c) const noexcept {
    for (int l = 0; l < N; ++l) {
      c.lit -= lit[l];
      c.clamped -= clamped[l];
      c.saturated -= saturated[l];
      c.reset -= reset[l];
    }
  }
};

constexpr std::size_t kPrefetchBlocks = 4;  // ~1.7 KB ahead: several hundred cycles of work
constexpr float kInv255 = 1.f / 255.f;
constexpr float kMeasuredToA = kInv255 * kFixed * kFixed;  // (C(t) / 255) / (L / kFixed) * kFixed
constexpr float kTargetToFixed = kInv255 * kFixed;

// Lanes [lane, lane + N) of state block `s`, tile entries [i, i + N).
template <int N>
[[gnu::always_inline]] inline void update_lanes(const StepConstants& k, Tile& t, StateBlock& s, int lane, int i,
                                                Acc<N>& acc) noexcept {
  using L = Lanes<N>;
  using F = typename L::F;
  using I = typename L::I;
  const F one = F{} + 1.f;
  const F distance = load<F>(&t.distance[i]);
  const typename L::U key = load<typename L::U>(&t.key[i]);
  const I surface = (distance > 0.f) & (distance < 1e30f) & (key != 0u);
  const I lit_before = cvt<I>(load<typename L::H>(&s.radiance[0][lane]) != kNoRadiance);
  // Not lit before and no surface now: nothing to learn, nothing to reset (and no
  // key to leave: an unlit pixel has none). Whole stretches off the object skip.
  if (!any(lit_before | surface)) return;
  const I has = k.update ? lit_before : I{};
  I clipped{};
  for (int c = 0; c < 3; ++c) {
    const F a = widen<N>(&s.a[c][lane]);
    const F light = widen<N>(&s.radiance[c][lane]);
    const F measured = cvt<F>((load<I>(&t.capture[i]) >> (8 * c)) & 0xFF);
    // 1 / max(L, 1) is 1 / L wherever L is used: L below min_radiance (> 1) keeps A.
    F e = measured * kMeasuredToA * (one / vmax(light, one));
    const I clip = measured >= k.saturation;  // a clipped capture only bounds A from below
    e = clip ? vmax(e, a) : e;
    e = vclamp(e, a * k.inv_ratio, a * k.ratio);
    e = vclamp(e, F{} + k.a_min, F{} + k.a_max);
    const I observed = has & (light >= k.min_radiance);
    const F updated = observed ? e : a;
    clipped |= observed & clip;
    store(&t.a_updated[c][i], updated);
    store(&s.a[c][lane], cvt<typename L::H>(cvt<I>(updated + 0.5f)));
  }
  acc.saturated += clipped != 0;
  if (!k.reset_on_change) return;
  const typename L::U previous = load<typename L::U>(&s.key[lane]);
  const I changed = surface & (key != previous);
  const typename L::S changed16 = cvt<typename L::S>(changed);
  // A(0): a0, or a0 times the printed reflectance under the pixel, in the A bounds.
  const typename L::H a0 =
      k.prior
          ? cvt<typename L::H>(cvt<I>(vclamp(F{} + k.a0 * load<F>(&t.prior[i]) + 0.5f, F{} + k.a_min, F{} + k.a_max)))
          : (typename L::H{} + static_cast<std::uint16_t>(k.a0));
  for (int c = 0; c < 3; ++c) {
    const auto a = load<typename L::H>(&s.a[c][lane]);
    store(&s.a[c][lane], changed16 ? a0 : a);
  }
  acc.reset += changed & (previous != 0u);
  store(&s.key[lane], surface ? key : typename L::U{});
}

template <int N>
[[gnu::always_inline]] inline void project_lanes(const StepConstants& k, Tile& t, const ModelBlock& m_block,
                                                 StateBlock& s, int lane, int i, Acc<N>& acc) noexcept {
  using L = Lanes<N>;
  using F = typename L::F;
  using I = typename L::I;
  const F one = F{} + 1.f;
  const F zero = F{};
  const F raw_distance = load<F>(&t.distance[i]);
  const typename L::U key = load<typename L::U>(&t.key[i]);
  const I surface = (raw_distance > 0.f) & (raw_distance < 1e30f) & (key != 0u);
  if (!any(surface | cvt<I>(load<typename L::H>(&s.radiance[0][lane]) != kNoRadiance))) {
    store(&t.out[i], I{});  // dark before and now
    return;
  }
  const F distance = surface ? raw_distance : one;  // finite everywhere, so no lane computes inf or NaN
  const F inv_d = load<F>(&m_block.inv_distance[lane]);

  // Eq. (5): (d(t) / d)^2; eq. (3): 1.
  const F r = distance * inv_d;
  F s_inv = k.proposed ? r * r : one;
  if (k.foreshortening)
    s_inv = s_inv * ((k.plane_distance * inv_d) / vmax(load<F>(&t.cos_incidence[i]), F{} + k.min_cos));
  F q[3];  // A^-1 C in fixed point
  for (int c = 0; c < 3; ++c) {
    const F target = cvt<F>((load<I>(&t.target[i]) >> (8 * c)) & 0xFF);
    q[c] = target * kTargetToFixed * (one / widen<N>(&s.a[c][lane]));
  }
  const F gain = s_inv * k.unscale;
  F m[9];  // V^-1 in int16 units
  for (int e = 0; e < 9; ++e) m[e] = widen<N>(&m_block.v_inv[e][lane]);
  F unclamped[3], p[3];
  I clamped{};
  I packed{};  // P as RGB bytes
  for (int c = 0; c < 3; ++c) {
    unclamped[c] =
        gain * (m[3 * c] * q[0] + m[3 * c + 1] * q[1] + m[3 * c + 2] * q[2] - widen<N>(&m_block.v_inv_e[c][lane]));
    p[c] = vclamp(unclamped[c], zero, one);
    clamped |= p[c] != unclamped[c];
    packed |= cvt<I>(p[c] * 255.f + 0.5f) << (8 * c);
  }
  store(&t.out[i], surface & packed);
  // The light the projection gives: q itself where P was not clamped; else
  // (d / d(t))^2 V P + E = q + V (P - P_unclamped) / s with V = adj(V^-1) / det(V^-1)
  // (so the next A is estimated against what was actually projected). The vector
  // is skipped where no lane clamped: the correction is zero there.
  F light[3] = {q[0], q[1], q[2]};
  if (any(clamped)) {
    const F adj[9] = {m[4] * m[8] - m[5] * m[7], m[2] * m[7] - m[1] * m[8], m[1] * m[5] - m[2] * m[4],
                      m[5] * m[6] - m[3] * m[8], m[0] * m[8] - m[2] * m[6], m[2] * m[3] - m[0] * m[5],
                      m[3] * m[7] - m[4] * m[6], m[1] * m[6] - m[0] * m[7], m[0] * m[4] - m[1] * m[3]};
    const F det = m[0] * adj[0] + m[1] * adj[3] + m[2] * adj[6];
    // V^-1 in int16 units has a determinant of order 1e12; a singular one (no
    // valid calibration gives it) keeps the light at q rather than inf or NaN.
    const F denominator = det * (k.unscale * s_inv);
    const I invertible = (det > 1.f) | (det < -1.f);
    const F inv = invertible ? one / (invertible ? denominator : one) : zero;
    const F delta[3] = {p[0] - unclamped[0], p[1] - unclamped[1], p[2] - unclamped[2]};
    for (int c = 0; c < 3; ++c)
      light[c] = q[c] + (adj[3 * c] * delta[0] + adj[3 * c + 1] * delta[1] + adj[3 * c + 2] * delta[2]) * inv;
  }
  for (int c = 0; c < 3; ++c) {
    const auto fixed = cvt<typename L::H>(cvt<I>(vclamp(light[c] * kFixed + 0.5f, zero, F{} + 65534.f)));
    store(&s.radiance[c][lane], cvt<typename L::S>(surface) ? fixed : (typename L::H{} + kNoRadiance));
  }
  acc.lit += surface;
  acc.clamped += surface & clamped;
}

// Asks for the block kPrefetchBlocks after `block`, so its fetch overlaps this
// block's arithmetic (the step waits on memory more than it computes). Integer
// address arithmetic: the block may lie past the array, and a prefetch never faults.
template <int Write, class Block>
[[gnu::always_inline]] inline void prefetch_ahead(const Block* block) noexcept {
  const auto ahead = reinterpret_cast<std::uintptr_t>(block) + kPrefetchBlocks * sizeof(Block);
  for (std::size_t b = 0; b < sizeof(Block); b += 64)
    __builtin_prefetch(reinterpret_cast<const void*>(ahead + b), Write);
}

// Compact pixels [first, first + count) with N-lane vectors: single lanes up to an
// N-aligned pixel, vectors of N, single lanes after the last whole vector. N = 1
// is the single-lane reference.
template <int N>
void run_update(const StepConstants& k, Tile& tile, StateBlock* state, std::size_t first, int count,
                Counts& counts) noexcept {
  static_assert(kLanes % N == 0);
  Acc<1> one;
  Acc<N> many;
  int i = 0;
  const auto single = [&](int at) {
    const std::size_t p = first + static_cast<std::size_t>(at);
    update_lanes<1>(k, tile, state[p / kLanes], static_cast<int>(p % kLanes), at, one);
  };
  for (; i < count && (first + static_cast<std::size_t>(i)) % N != 0; ++i) single(i);
  for (; i + N <= count; i += N) {
    const std::size_t p = first + static_cast<std::size_t>(i);
    if (p % kLanes == 0) prefetch_ahead<1>(state + p / kLanes);
    update_lanes<N>(k, tile, state[p / kLanes], static_cast<int>(p % kLanes), i, many);
  }
  for (; i < count; ++i) single(i);
  one.add_to(counts);
  many.add_to(counts);
}

template <int N>
void run_project(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state, std::size_t first,
                 int count, Counts& counts) noexcept {
  static_assert(kLanes % N == 0);
  Acc<1> one;
  Acc<N> many;
  int i = 0;
  const auto single = [&](int at) {
    const std::size_t p = first + static_cast<std::size_t>(at);
    project_lanes<1>(k, tile, model[p / kLanes], state[p / kLanes], static_cast<int>(p % kLanes), at, one);
  };
  for (; i < count && (first + static_cast<std::size_t>(i)) % N != 0; ++i) single(i);
  for (; i + N <= count; i += N) {
    const std::size_t p = first + static_cast<std::size_t>(i);
    if (p % kLanes == 0) prefetch_ahead<0>(model + p / kLanes);
    project_lanes<N>(k, tile, model[p / kLanes], state[p / kLanes], static_cast<int>(p % kLanes), i, many);
  }
  for (; i < count; ++i) single(i);
  one.add_to(counts);
  many.add_to(counts);
}

// Both in one pass over the pixels, for the step without an atlas (nothing has to
// happen between them): the state and tile entries of a vector are loaded once.
template <int N>
void run_fused(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state, std::size_t first,
               int count, Counts& counts) noexcept {
  static_assert(kLanes % N == 0);
  Acc<1> one;
  Acc<N> many;
  int i = 0;
  const auto single = [&](int at) {
    const std::size_t p = first + static_cast<std::size_t>(at);
    const int lane = static_cast<int>(p % kLanes);
    update_lanes<1>(k, tile, state[p / kLanes], lane, at, one);
    project_lanes<1>(k, tile, model[p / kLanes], state[p / kLanes], lane, at, one);
  };
  for (; i < count && (first + static_cast<std::size_t>(i)) % N != 0; ++i) single(i);
  for (; i + N <= count; i += N) {
    const std::size_t p = first + static_cast<std::size_t>(i);
    if (p % kLanes == 0) {
      prefetch_ahead<0>(model + p / kLanes);
      prefetch_ahead<1>(state + p / kLanes);
    }
    const int lane = static_cast<int>(p % kLanes);
    update_lanes<N>(k, tile, state[p / kLanes], lane, i, many);
    project_lanes<N>(k, tile, model[p / kLanes], state[p / kLanes], lane, i, many);
  }
  for (; i < count; ++i) single(i);
  one.add_to(counts);
  many.add_to(counts);
}

}  // namespace
}  // namespace fabmark::compensation::kernel
