// SPDX-License-Identifier: MIT
// Closed, outward-oriented test objects. The cone is the paper's (section 4.1: a
// 100 x 100 x 100 mm bounding box): base radius 50 mm on z = 0, apex at z = 100.
#pragma once

#include "app/geometry/mesh.hpp"

namespace fabmark::geometry {

// `segments` is rounded up to a multiple of 4 so the bounding box is exact.
// The cone has texture coordinates (corner_uvs), so a picture can be shown on it:
// the side unwrapped cylindrically (u = angle about z from +x, counter-clockwise,
// over one turn; v = z / height, 1 at the apex; the seam at +x, where u jumps
// from 1 back to 0) and the base as the disc inscribed in the image (u = 0.5 -
// x / 2r, v = 0.5 + y / 2r: upright, not mirrored, seen from below).
TriangleMesh make_cone(double radius = 50, double height = 100, int segments = 96);
TriangleMesh make_ball(double radius = 50, int segments = 64, int rings = 32);
TriangleMesh make_cylinder(double radius = 50, double height = 100, int segments = 96);
TriangleMesh make_cube(double size = 100);
// A flat square plate (thickness > 0, so it is closed) lying in z in [-thickness, 0],
// its top face z = 0 facing +z.
TriangleMesh make_plate(double width, double height, double thickness = 2);

}  // namespace fabmark::geometry
