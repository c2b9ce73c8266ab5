// SPDX-License-Identifier: MIT
// What a `fabmark export` is asked for: the printer kind, the appearance, and the
// print parameters every output of the fabrication module is made to.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "app/markers/marker_geometry.hpp"
#include "app/markers/printed_marker.hpp"

namespace fabmark::fabrication {

// fullcolour: inkjet full-colour or PolyJet (naive, smoothing: paper 3.2.1);
// dual_fdm: two filaments, no gradations (covering).
enum class Printer { fullcolour, dual_fdm };

const char* to_string(Printer p) noexcept;
bool parse_printer(const std::string& text, Printer& out) noexcept;

using Rgb = std::array<std::uint8_t, 3>;

struct ExportOptions {
  Printer printer = Printer::fullcolour;
  markers::Appearance appearance = markers::Appearance::naive;
  // Paper section 4.1: RGB (77, 77, 77) markers on (255, 255, 255).
  Rgb marker_rgb = {77, 77, 77};
  Rgb background_rgb = {255, 255, 255};
  double smoothing_sigma_s = markers::kDefaultSmoothingSigmaS;

  // Full colour: texels per inch on the surface (the ProJet CJP 660Pro prints
  // 600 x 540 dpi) and the gutter around each chart, 2^3 texels so three mipmap
  // levels never mix two charts.
  double dpi = 600;
  int gutter_texels = 8;

  // Dual FDM: the white layer over the inlays (paper 3.2.1, covering), the inlays'
  // thickness below it, and the printer's line width (its XY resolution).
  double cover_mm = 0.4;
  double inlay_depth_mm = 1.0;
  double nozzle_mm = 0.4;

  // Marker sizes a print can carry. Below 2 mm the marker's finest part (the gap,
  // 0.1 s) is 0.2 mm: half an FDM line, and under a pixel of the paper's IR cameras
  // at 500 mm (about 0.36 mm); above 100 mm one marker is larger than the paper's
  // objects.
  double min_size_mm = 2;
  double max_size_mm = 100;

  [[nodiscard]] double texel_mm() const noexcept { return 25.4 / dpi; }
  // The printer's smallest printable dot: one texel, or one extrusion line.
  [[nodiscard]] double resolution_mm() const noexcept {
    return printer == Printer::fullcolour ? texel_mm() : nozzle_mm;
  }
  [[nodiscard]] markers::PrintedMarker printed() const noexcept {
    return markers::printed_marker(appearance, smoothing_sigma_s);
  }
};

}  // namespace fabmark::fabrication
