// SPDX-License-Identifier: MIT
// The step kernel with 8-lane vectors, compiled with -mavx2 (x86-64 only) and
// called only where the CPU has AVX2 (kernel::best_path()). No FMA: the results
// are those of the baseline paths, bit for bit.
#include "app/compensation/step_kernel.hpp"
#include "app/compensation/step_kernel_lanes.hpp"

namespace fabmark::compensation::kernel {

void update_reflectance_avx2(const StepConstants& k, Tile& tile, StateBlock* state, std::size_t first, int count,
                             Counts& counts) noexcept {
  run_update<8>(k, tile, state, first, count, counts);
}

void project_avx2(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state, std::size_t first,
                  int count, Counts& counts) noexcept {
  run_project<8>(k, tile, model, state, first, count, counts);
}

void update_and_project_avx2(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state,
                             std::size_t first, int count, Counts& counts) noexcept {
  run_fused<8>(k, tile, model, state, first, count, counts);
}

}  // namespace fabmark::compensation::kernel
