// SPDX-License-Identifier: MIT
// The printer between the nominal print (printed_marker.hpp: 77/255 grey on white,
// sharp or smoothed) and what the object really carries. A real printer darkens
// mid-tones (dot gain: the ink spreads beyond each halftone dot), shifts the ink's
// colour a little per channel, and softens edges by the spread of the ink. The
// virtual rig prints its object through this model; the appliance renders its
// prior with the nominal print and never knows these numbers, as it would not on a
// real rig.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace fabmark::markers {

struct PrintModel {
  // Tone-value increase at 50 % coverage (ISO 12647-2 quotes the dot gain of a
  // print at the 50 % patch). Coverage a = 1 - nominal reflectance (solid ink
  // taken as black) becomes a + 4 g a (1 - a): the usual parabola, largest at 50 %
  // and zero at paper and solid ink.
  double dot_gain = 0;
  // The ink's visible density per camera channel (R, G, B): reflectance r becomes
  // 1 - k_c (1 - r), so white stays white and the grey ink leans to a colour.
  Eigen::Vector3d ink_density_rgb = Eigen::Vector3d::Ones();
  // Extra Gaussian edge blur from the ink's spread, units of the marker size s;
  // added in quadrature to the appearance's own blur.
  double edge_blur_s = 0;

  [[nodiscard]] bool identity() const noexcept {
    return dot_gain == 0 && edge_blur_s == 0 && ink_density_rgb == Eigen::Vector3d::Ones();
  }
  // What a nominal reflectance (relative to the white background) prints as.
  [[nodiscard]] double reflectance(double nominal) const noexcept {
    const double a = std::clamp(1 - nominal, 0.0, 1.0);
    return 1 - std::clamp(a + 4 * dot_gain * a * (1 - a), 0.0, 1.0);
  }
  // What a nominal edge blur (units of s) prints as.
  [[nodiscard]] double blur_s(double nominal_s) const noexcept {
    return std::sqrt(nominal_s * nominal_s + edge_blur_s * edge_blur_s);
  }
};

}  // namespace fabmark::markers
