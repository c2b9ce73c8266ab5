// SPDX-License-Identifier: MIT
// Is this layout printable on this mesh? Refuses what cannot be printed (a marker
// off the surface or facing into it, a size out of range, markers whose rings
// overlap), naming the marker; measures what can be printed but may not work (a
// feature finer than the printer, a surface too curved for the marker) and says
// so as warnings for the print report.
#pragma once

#include <string>
#include <vector>

#include "app/fabrication/export_options.hpp"
#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "platform/status.hpp"

namespace fabmark::fabrication {

struct MarkerCheck {
  double size_mm = 0;
  double surface_distance_mm = 0;  // centre to the nearest surface point
  double normal_angle_deg = 0;     // layout normal against the surface's there
  double plane_deviation_mm = 0;   // max |(q - centre) . n| over the surface within s/2
  double normal_spread_deg = 0;    // max angle of the surface normal within s/2 to n
  double smallest_feature_mm = 0;  // the gap between checker and ring, 0.1 s
};

struct Warning {
  int marker = -1;  // -1: the whole print
  std::string text;
};

struct LayoutCheck {
  std::vector<MarkerCheck> markers;
  std::vector<Warning> warnings;
  double smallest_feature_mm = 0;
};

// A centre farther from the surface than this is refused: the issue asks for every
// printed centre within 0.1 mm of the layout, and the print puts it on the surface.
constexpr double kMaxSurfaceDistanceMm = 0.1;

// `name` (the layout file) starts every message.
Result<LayoutCheck> check_layout(const geometry::TriangleMesh& mesh, const markers::MarkerLayout& layout,
                                 const ExportOptions& options, const std::string& name);

}  // namespace fabmark::fabrication
