// SPDX-License-Identifier: MIT
// The virtual rig's built-in scene: the paper's cone (100 mm box) carrying a fixed,
// documented test layout of 17 markers (the paper's count for the cone), used when
// no layout file is given. Heights and angles are irregular on purpose so the
// inter-marker distances are distinct:
//   z = 15 mm: 6 markers at 0, 55, 118, 170, 235, 290 degrees
//   z = 38 mm: 6 markers at 25, 92, 140, 205, 262, 330 degrees
//   z = 60 mm: 4 markers at 10, 100, 190, 300 degrees
//   z = 80 mm: 1 marker at 60 degrees
// each 11 mm across, tangent along the cone's slant towards the apex.
#pragma once

#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"

namespace fabmark::sim {

markers::MarkerLayout cone_test_layout(const geometry::TriangleMesh& cone, double marker_size_mm = 11.0);

}  // namespace fabmark::sim
