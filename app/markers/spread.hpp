// SPDX-License-Identifier: MIT
// Evenly spread marker placement: farthest-point sampling over the surface points
// that are flat enough for a marker of the given size. It is the baseline the
// genetic placement (paper section 3.2.2) is compared with, and the layout the
// registration tests and the pose evaluation use.
//
// Flatness test, per candidate point p with face normal n, over the dense surface
// samples q within the marker's radius s/2 of p:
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

#include <cstdint>
#include <string>

#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "platform/status.hpp"

namespace fabmark::markers {

struct SpreadConfig {
  int markers = 17;
  double size_mm = 10;
  double flatness = 0.05;          // of the size
  double max_normal_angle = 0.35;  // radians, ~20 degrees
  std::size_t samples = 40000;     // dense surface samples
  // The objects stand on z = 0 (paper_objects.hpp): a marker on a face pointing
  // down (normal z below -cos 25 degrees) is on the table side and never seen.
  bool exclude_underside = true;
  std::uint64_t seed = 1;
};

Result<MarkerLayout> spread_markers(const geometry::TriangleMesh& mesh, const std::string& mesh_name,
                                    const SpreadConfig& config);

}  // namespace fabmark::markers
