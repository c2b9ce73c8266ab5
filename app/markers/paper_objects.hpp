// SPDX-License-Identifier: MIT
// The paper's projection objects (section 4.1) in model coordinates (mm): the cone
// (100 x 100 x 100 mm, make_cone()) and the Stanford bunny scaled to the paper's
// 127 x 99 x 126 mm bounding box. The bunny is scaled uniformly (a printed bunny is
// not stretched). Candidate orientations are the file's own axes and the file's
// up (+y) turned to +z, each with the four quarter turns about z: axis
// permutations that keep the frame right-handed. The one whose extents best match
// the paper's box in log-ratio least squares wins, and the uniform scale is that
// fit's geometric mean ratio. The object is then centred in x, y and stands on z = 0.
#pragma once

#include <string>

#include "app/geometry/mesh.hpp"
#include "platform/status.hpp"

namespace fabmark::markers {

// The paper bunny's bounding box, mm (x, y, z).
inline constexpr double kBunnyBox[3] = {127, 99, 126};

// `bunny_ply` is tests/data/bunny.ply or another copy of it.
Result<geometry::TriangleMesh> make_paper_bunny(const std::string& bunny_ply);

// "cone", "bunny" (read from `bunny_ply`) or a mesh file.
Result<geometry::TriangleMesh> load_object(const std::string& what, const std::string& bunny_ply);

}  // namespace fabmark::markers
