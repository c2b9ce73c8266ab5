// SPDX-License-Identifier: MIT
// Turns what an IR camera sees (a render::SurfaceBuffer) into the image its sensor
// records: Lambertian reflection of the strobed IR sources with inverse-square
// fall-off (so the object is visibly unevenly lit) plus the printed surface's
// glossy lobe (rig::Gloss, its half-vector between source and camera), ambient IR,
// motion blur over the exposure (motion_blur.hpp), optical blur, the lens's
// vignetting (cos^4 of the ray's angle, rig::Vignetting), shot and read noise, 8- or
// 10-bit quantisation. A frame exposed while the strobe did not fire sees the
// ambient IR only.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/render/surface_renderer.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/motion_blur.hpp"
#include "app/sim/specular_table.hpp"

namespace fabmark::sim {

// Standard-normal samples from a fixed table indexed by a fast generator: far
// cheaper per pixel than Box-Muller, and bit-identical for a seed everywhere.
class NoiseSource {
 public:
  NoiseSource();
  static constexpr std::size_t kTableSize = 1 << 14;
  [[nodiscard]] float gaussian(std::uint64_t& state) const noexcept;
  [[nodiscard]] const float* table() const noexcept { return table_.data(); }
  static std::uint64_t next(std::uint64_t& state) noexcept;
  static std::uint64_t seed_for(std::uint64_t seed, std::uint64_t stream) noexcept;

 private:
  std::vector<float> table_;
};

class IrImager {
 public:
  // camera_from_left: this camera's pose relative to IR-left (identity for the left).
  IrImager(const rig::VirtualWorld& rig, const geometry::RigidTransform& camera_from_left);

  // `out` becomes CV_8UC1 (8-bit sensor) or CV_16UC1 holding 0..1023 (10-bit).
  // `motion`: the object's motion over the exposure, measured on `view` (none: still).
  void expose(const render::SurfaceBuffer& view, const render::SurfaceRenderer& renderer, bool strobe_lit,
              std::uint64_t seed, cv::Mat& out, MotionBlur* motion = nullptr);
  // What is in view is not the printed object (the calibration's paper board): matte.
  void set_matte() noexcept { specular_ = SpecularTable{}; }

 private:
  const rig::VirtualWorld& rig_;
  std::vector<Eigen::Vector3f> sources_;  // in this camera's frame
  std::vector<float> intensities_;
  NoiseSource noise_;
  SpecularTable specular_;
  float vignetting_ = 0;     // rig::Vignetting::ir
  std::vector<float> lens_;  // its factor per pixel
  cv::Mat irradiance_, blurred_;
  std::vector<float> sd_by_level_;
};

}  // namespace fabmark::sim
