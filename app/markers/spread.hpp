// SPDX-License-Identifier: MIT
// Evenly spread marker placement: farthest-point sampling over the surface points
// that are flat enough for a marker of the given size. It is the baseline the
// genetic placement (paper section 3.2.2) is compared with, and the layout the
// registration tests and the pose evaluation use.
//
// The flatness test is flatness.hpp's.
#pragma once

#include <cstdint>
#include <string>

#include "app/geometry/mesh.hpp"
#include "app/markers/flatness.hpp"
#include "app/markers/layout.hpp"
#include "platform/status.hpp"

namespace fabmark::markers {

struct SpreadConfig {
  int markers = 17;
  double size_mm = 10;
  FlatnessConfig surface;
  std::size_t samples = 40000;  // dense surface samples
  std::uint64_t seed = 1;
};

Result<MarkerLayout> spread_markers(const geometry::TriangleMesh& mesh, const std::string& mesh_name,
                                    const SpreadConfig& config);

}  // namespace fabmark::markers
