// SPDX-License-Identifier: MIT
// The object the virtual rig shows: a mesh, its marker layout and the markers'
// appearance, with the per-band marker textures and a per-triangle index of the
// markers that touch each triangle (so shading visits only nearby markers).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "app/markers/marker_geometry.hpp"
#include "app/markers/print_model.hpp"
#include "app/markers/printed_marker.hpp"

namespace fabmark::render {

struct AppearanceOptics {
  // Reflectance of the marker material relative to the background, per band, and
  // the blur (units of marker size s) of its edges as seen in that band.
  double ir_reflectance = markers::kNaiveMarkerReflectance;
  double ir_blur_s = 0;
  double visible_reflectance = markers::kNaiveMarkerReflectance;
  double visible_blur_s = 0;

  // Naive: printed 77/255 on white, sharp in both bands. Smoothing: the printed
  // texture low-passed by a Gaussian of `smoothing_sigma_s`. Covering: a thin white
  // layer over the marker scatters light, far more in the visible band (the marker
  // nearly vanishes) than in IR, where it stays detectable but softer (paper 3.2.1,
  // Fig. 6 bottom row).
  static AppearanceOptics of(markers::Appearance a, double smoothing_sigma_s = markers::kDefaultSmoothingSigmaS);
  // The same optics as a printer that is not the nominal one prints them: its dot
  // gain darkens both bands (the same ink), its ink spread adds to each band's blur.
  // The ink's colour shift is per camera channel and so the RGB capture's business.
  [[nodiscard]] AppearanceOptics printed_by(const markers::PrintModel& printer) const noexcept;
};

class SceneObject {
 public:
  // `printer`: how the object was really printed. The appliance builds its prior
  // with the default, the nominal print; only the virtual rig's truth passes the
  // world's printer (rig::VirtualWorld::print), which the appliance does not know.
  SceneObject(geometry::TriangleMesh mesh, markers::MarkerLayout layout, markers::Appearance appearance,
              double smoothing_sigma_s = markers::kDefaultSmoothingSigmaS, const markers::PrintModel& printer = {});

  [[nodiscard]] const geometry::TriangleMesh& mesh() const noexcept { return mesh_; }
  [[nodiscard]] const markers::MarkerLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] markers::Appearance appearance() const noexcept { return appearance_; }
  [[nodiscard]] double smoothing_sigma_s() const noexcept { return smoothing_sigma_s_; }
  [[nodiscard]] const markers::PrintModel& printer() const noexcept { return printer_; }
  [[nodiscard]] const markers::MarkerTexture& ir_texture() const noexcept { return ir_texture_; }
  [[nodiscard]] const markers::MarkerTexture& visible_texture() const noexcept { return visible_texture_; }
  // layout().markers[i]'s frame, for the renderer's inner loop.
  [[nodiscard]] const markers::MarkerFrame& marker_frame(std::uint32_t i) const noexcept { return frames_[i]; }
  // Markers whose texture square overlaps triangle t: indices into layout().markers.
  [[nodiscard]] std::span<const std::uint32_t> markers_near(std::uint32_t triangle) const noexcept {
    return {marker_index_.data() + marker_offset_[triangle], marker_offset_[triangle + 1] - marker_offset_[triangle]};
  }

 private:
  geometry::TriangleMesh mesh_;
  markers::MarkerLayout layout_;
  markers::Appearance appearance_;
  double smoothing_sigma_s_;
  markers::PrintModel printer_;
  markers::MarkerTexture ir_texture_;
  markers::MarkerTexture visible_texture_;
  std::vector<markers::MarkerFrame> frames_;  // per marker of layout_
  std::vector<std::uint32_t> marker_offset_;  // CSR: triangle -> [offset, next offset)
  std::vector<std::uint32_t> marker_index_;
};

}  // namespace fabmark::render
