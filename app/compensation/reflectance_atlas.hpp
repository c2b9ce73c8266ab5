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
// [origin, origin + 1024 voxel); never 0, which means "no surface".
std::uint32_t surface_key(const Eigen::Vector3f& point_model, const Eigen::Vector3f& origin, float voxel_mm) noexcept;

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
  [[nodiscard]] std::size_t capacity() const noexcept { return keys_.size(); }

 private:
  [[nodiscard]] std::size_t slot(std::uint32_t key) const noexcept;
  std::vector<std::uint32_t> keys_;  // 0 = empty
  std::vector<float> values_;        // 3 per slot
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace fabmark::compensation
