// SPDX-License-Identifier: MIT
// Reflectance A kept in the object's own coordinates, so that it moves with the
// object: a fixed-capacity open-addressing hash from a model-space voxel (a surface
// key) to the A estimated there. After the object moves, a camera pixel that now
// sees a surface point already estimated starts from that point's A instead of
// A(0) = 1, so the first frames after a move need not re-learn the markers.
// Sized once; lookups and stores never allocate and probe a bounded number of slots.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace fabmark::compensation {

// Key of the model-space voxel containing `point_model` (mm): 10 bits per axis over
// [origin, origin + 1023 voxel), clamped there; never 0, which means "no surface".
// `object` (0-3) takes the top two bits: several objects share one memory without
// their voxels meeting.
std::uint32_t surface_key(const Eigen::Vector3f& point_model, const Eigen::Vector3f& origin, float voxel_mm,
                          std::uint32_t object = 0) noexcept;

class ReflectanceAtlas {
 public:
  static constexpr int kMaxProbes = 16;  // bounded work per lookup; a full table drops stores

  explicit ReflectanceAtlas(int capacity_log2 = 20);

  // Pointer to the stored A (3 floats, RGB) or nullptr.
  [[nodiscard]] const float* find(std::uint32_t key) const noexcept;
  // False if the key's probe window is full (the estimate is then not kept).
  bool store(std::uint32_t key, const float* a) noexcept;
  void clear() noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return slots_.size(); }

 private:
  // A key and its A side by side, four to a cache line: a lookup, hit or miss,
  // usually costs one line (the table is far larger than the caches, and the
  // surface pixels of a frame meet their voxels in no order the cache can use).
  struct alignas(16) Slot {
    std::uint32_t key = 0;  // 0 = empty
    float a[3] = {0, 0, 0};
  };
  [[nodiscard]] std::size_t slot(std::uint32_t key) const noexcept;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace fabmark::compensation
