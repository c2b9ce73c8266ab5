// SPDX-License-Identifier: MIT
// The two bodies of a dual-extrusion print (paper section 3.2.1, covering): grey
// inlays where the marker is dark, sunk under a white cover layer, and the white
// rest of the object.
//
// Each dark part of a marker (the ring; checker quadrants I and III) is a region of
// the marker's tangent plane, meshed in that plane and extruded: every point is
// dropped onto the surface along -n (a ray cast), moved `cover_mm` inwards along
// the surface's normal there (the top of the inlay), and `inlay_depth_mm` further
// along -n (its bottom); the region's outline gives the walls. An inlay is
// therefore a closed shell under the surface. The white body is the original
// surface plus every inlay's shell turned inside out: cavities the inlays fill
// exactly, so the bodies cannot overlap and their volumes sum to the original's.
// The two checker quadrants meet only at the marker centre; each is inset by
// kCheckerInsetMm from both axes so every body is a 2-manifold (0.05 mm between
// them, an eighth of an FDM line: the printer cannot show it).
#pragma once

#include <string>

#include "app/fabrication/export_options.hpp"
#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "platform/status.hpp"

namespace fabmark::fabrication {

constexpr double kCheckerInsetMm = 0.025;
// The least material under an inlay's bottom: one 0.2 mm FDM layer.
constexpr double kMinFloorMm = 0.2;

struct InlayBodies {
  geometry::TriangleMesh white;   // outer surface + one cavity per inlay
  geometry::TriangleMesh inlays;  // one closed shell per dark part of every marker
  double original_volume_mm3 = 0;
  double white_volume_mm3 = 0;
  double inlay_volume_mm3 = 0;
};

// Signed volume enclosed by a closed, outward-oriented mesh (divergence theorem).
double enclosed_volume(const geometry::TriangleMesh& mesh);

// The mesh must be closed; refuses (naming the marker) an inlay that would not lie
// inside the object with the full cover over its top and kMinFloorMm under it.
Result<InlayBodies> make_inlay_bodies(const geometry::TriangleMesh& mesh, const markers::MarkerLayout& layout,
                                      const ExportOptions& options, const std::string& name);

}  // namespace fabmark::fabrication
