// SPDX-License-Identifier: MIT
// Is the surface under a marker flat enough to print it? The test shared by the
// evenly spread layout (spread.hpp) and the genetic placement's candidate sites
// (app/placement/candidate_sites.hpp).
//
// Per candidate point p with face normal n, over the dense surface samples q
// within the marker's radius s/2 of p:
//   - the marker plane fits: max |(q - p) . n| <= flatness * s. The marker is
//     drawn on the tangent plane and printed on the surface below it; the default
//     5% of s (0.5 mm for 10 mm markers: the cone's side where its radius is over
//     ~22 mm) bends the ring by far less than its width, and the checker corner,
//     which stays on the surface, is what is measured (paper section 3.2.1), and
//   - no crease: every sample's normal is within max_normal_angle of n (the cone's
//     rim, the bunny's ears), and
//   - enough surface: at least half the expected sample count lies in the disk
//     (not at a boundary or on a thin part).
// Surfaces facing down (the base the object stands on) are excluded by default.
// The marker normal is the mean normal of the disk's samples; the tangent is the
// model's +z projected on the marker plane (the model's +x where the normal is
// near z), so every marker's in-plane orientation is reproducible.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "app/geometry/mesh.hpp"
#include "app/geometry/surface_sampling.hpp"
#include "app/markers/layout.hpp"

namespace fabmark::markers {

struct FlatnessConfig {
  double flatness = 0.05;          // of the size
  double max_normal_angle = 0.35;  // radians, ~20 degrees
  // The objects stand on z = 0 (paper_objects.hpp): a marker on a face pointing
  // down (normal z below -cos 25 degrees) is on the table side and never seen.
  bool exclude_underside = true;
};

class FlatnessTest {
 public:
  // `samples` dense area-uniform samples (deterministic for `seed`); queries up to
  // `max_size_mm` are efficient.
  FlatnessTest(const geometry::TriangleMesh& mesh, std::size_t samples, std::uint64_t seed, double max_size_mm);

  [[nodiscard]] const std::vector<geometry::SurfaceSample>& samples() const noexcept { return samples_; }
  // The marker of diameter `size_mm` centred on sample `index`, or nothing when
  // the surface there fails the test.
  [[nodiscard]] std::optional<MarkerPlacement> fit(std::size_t index, double size_mm,
                                                   const FlatnessConfig& config) const;

 private:
  template <typename F>
  void for_each_within(const Eigen::Vector3d& p, double radius, F&& f) const;
  [[nodiscard]] Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  static std::int64_t pack(const Eigen::Vector3i& c);

  std::vector<geometry::SurfaceSample> samples_;
  double density_ = 0;  // samples per mm^2
  double cell_ = 1;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace fabmark::markers
