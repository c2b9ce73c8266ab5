// SPDX-License-Identifier: MIT
#include "app/compensation/step_kernel.hpp"

#include "app/compensation/step_kernel_lanes.hpp"

namespace fabmark::compensation::kernel {

#if defined(FABMARK_HAVE_AVX2_KERNEL)
// step_kernel_avx2.cpp, compiled with -mavx2.
void update_reflectance_avx2(const StepConstants& k, Tile& tile, StateBlock* state, std::size_t first, int count,
                             Counts& counts) noexcept;
void project_avx2(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state, std::size_t first,
                  int count, Counts& counts) noexcept;
void update_and_project_avx2(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state,
                             std::size_t first, int count, Counts& counts) noexcept;
#endif

bool available(Path path) noexcept {
  if (path != Path::avx2) return true;
#if defined(FABMARK_HAVE_AVX2_KERNEL)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

Path best_path() noexcept { return available(Path::avx2) ? Path::avx2 : Path::portable; }

void update_reflectance(const StepConstants& k, Tile& tile, StateBlock* state, std::size_t first, int count, Path path,
                        Counts& counts) noexcept {
  switch (path) {
    case Path::single_lane: return run_update<1>(k, tile, state, first, count, counts);
#if defined(FABMARK_HAVE_AVX2_KERNEL)
    case Path::avx2: return update_reflectance_avx2(k, tile, state, first, count, counts);
#endif
    default: return run_update<4>(k, tile, state, first, count, counts);
  }
}

void project(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state, std::size_t first,
             int count, Path path, Counts& counts) noexcept {
  switch (path) {
    case Path::single_lane: return run_project<1>(k, tile, model, state, first, count, counts);
#if defined(FABMARK_HAVE_AVX2_KERNEL)
    case Path::avx2: return project_avx2(k, tile, model, state, first, count, counts);
#endif
    default: return run_project<4>(k, tile, model, state, first, count, counts);
  }
}

void update_and_project(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state,
                        std::size_t first, int count, Path path, Counts& counts) noexcept {
  switch (path) {
    case Path::single_lane: return run_fused<1>(k, tile, model, state, first, count, counts);
#if defined(FABMARK_HAVE_AVX2_KERNEL)
    case Path::avx2: return update_and_project_avx2(k, tile, model, state, first, count, counts);
#endif
    default: return run_fused<4>(k, tile, model, state, first, count, counts);
  }
}

}  // namespace fabmark::compensation::kernel
