// SPDX-License-Identifier: MIT
// The printed marker appearance over a whole layout, as a function of the surface
// point: how dark (0 = background, 1 = marker colour) the print is there, and the
// colour that means. Built on markers::printed_marker and MarkerTexture, the
// definition the virtual rig shades with, so an export prints what the rig saw.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "app/fabrication/export_options.hpp"
#include "app/markers/layout.hpp"
#include "app/markers/marker_geometry.hpp"

namespace fabmark::fabrication {

class MarkerPaint {
 public:
  // Every marker printed alike.
  MarkerPaint(const markers::MarkerLayout& layout, const markers::PrintedMarker& printed);
  // Marker m printed as per_marker[m] (smoothing designed per size).
  MarkerPaint(const markers::MarkerLayout& layout, std::vector<markers::PrintedMarker> per_marker);

  // Ink goes only on surface facing the marker's way: cos of the angle between the
  // surface normal and the marker's above this (about 78 degrees). A ring that
  // runs over an edge is cut there instead of printed on the far side; on a
  // surface flat enough for a marker (the layout check's warnings) nothing is cut.
  static constexpr float kMinFacing = 0.2f;

  // Max over the markers listed (all when empty) of their darkness at surface
  // point p with outward normal n.
  [[nodiscard]] float darkness_at(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                  std::span<const std::uint32_t> candidates = {}) const;
  // Distance from marker m's centre beyond which it prints nothing: the ring
  // (0.5 s) plus three blur sigmas, where the blurred edge is down to 0.13% of the
  // marker's contrast (less than one 8-bit level of the 77-on-255 difference).
  [[nodiscard]] double reach_mm(std::size_t m) const;
  [[nodiscard]] const markers::MarkerLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] const markers::PrintedMarker& printed(std::size_t m) const { return printed_[m]; }

 private:
  markers::MarkerLayout layout_;
  std::vector<markers::PrintedMarker> printed_;   // per marker
  std::vector<markers::MarkerTexture> coverage_;  // 1 - darkness, units of s: one per distinct blur
  std::vector<std::size_t> texture_of_;           // per marker, into coverage_
};

// background * (1 - darkness) + marker * darkness, rounded.
Rgb mix_colour(const Rgb& background, const Rgb& marker, float darkness) noexcept;

}  // namespace fabmark::fabrication
