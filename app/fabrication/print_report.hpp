// SPDX-License-Identifier: MIT
// The print report of `fabmark export`: what was made (marker count and sizes,
// the smallest feature against the printer's dot, the files) and the warnings, as
// text for a person, JSON for a program, and a picture (every marker's baked chart
// at the print resolution, a red frame where a warning names the marker).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/fabrication/export_options.hpp"
#include "app/fabrication/layout_check.hpp"
#include "app/fabrication/smoothing_design.hpp"
#include "app/fabrication/texture_atlas.hpp"

namespace fabmark::fabrication {

struct OutputFile {
  std::string name;  // inside the output folder
  std::string what;
};

struct PrintReport {
  std::string object;
  std::string layout_name;
  ExportOptions options;
  LayoutCheck check;
  std::vector<OutputFile> files;
  // Full colour
  cv::Size atlas_size;
  std::size_t textured_triangles = 0;
  std::size_t coloured_vertices = 0, coloured_triangles = 0;
  double coloured_max_edge_mm = 0;  // the vertex-coloured mesh's edge limit under the markers
  // Dual FDM
  double original_volume_mm3 = 0, white_volume_mm3 = 0, inlay_volume_mm3 = 0;
  std::size_t white_triangles = 0, inlay_triangles = 0;
  std::vector<SmoothingDesign> smoothing;  // when the blur was designed per size
  double seconds = 0;
};

std::string report_text(const PrintReport& report);
std::string report_json(const PrintReport& report);
// One tile per marker, cut from the atlas (OpenCV BGR).
cv::Mat report_picture(const PrintReport& report, const cv::Mat& atlas_bgr, const std::vector<Chart>& charts);

}  // namespace fabmark::fabrication
