// SPDX-License-Identifier: MIT
// `fabmark export` without the command line: checks the layout against the mesh,
// then writes the printer's files and the print report into one folder.
//
// Full colour (naive, smoothing): <stem>_textured.obj + .mtl + _atlas.png (charts
// baked at the print resolution), <stem>_vertex_colour.ply (per-vertex colour on a
// mesh refined under the markers), <stem>_textured.3mf (texture2dgroup).
// Dual FDM (covering): <stem>_white.stl, <stem>_inlays.stl, <stem>_dual.3mf (two
// objects, two base materials).
// Both: print_report.txt, print_report.json, print_report.png.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "app/fabrication/export_options.hpp"
#include "app/fabrication/print_report.hpp"
#include "app/fabrication/smoothing_design.hpp"
#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "platform/status.hpp"

namespace fabmark::fabrication {

struct ExportRequest {
  geometry::TriangleMesh mesh;
  std::string object;  // what the mesh is ("cone", "bunny", a path): names the files
  markers::MarkerLayout layout;
  std::string layout_name;  // the layout file: starts every message about it
  ExportOptions options;
  std::string out_dir;
  // Smoothing blur per marker size (smoothing_design.hpp); a size without one
  // prints with options.smoothing_sigma_s.
  std::vector<SmoothingDesign> smoothing;
};

// The edge limits under the markers. Charts: a tenth of the marker, so a chart is
// the marker's neighbourhood, not a sliver of a long triangle. Vertex colours: a
// quarter of the smallest feature (the 0.1 s gap), so each feature spans at least
// four vertices across.
constexpr double kChartEdgeFraction = 0.1;
constexpr double kColourEdgeOfFeature = 0.25;

// `progress` (may be empty) hears one line per step.
Result<PrintReport> export_print(const ExportRequest& request,
                                 const std::function<void(const std::string&)>& progress = {});

}  // namespace fabmark::fabrication
