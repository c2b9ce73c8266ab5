// SPDX-License-Identifier: MIT
// What is printed for each appearance technique (paper section 3.2.1, Fig. 3) and
// the printed reflectance at a point of the surface: the one definition the
// virtual rig shades with and the fabrication exports bake from.
//
// naive      the marker in RGB (77,77,77) on white (section 4.1), sharp edges
// smoothing  the naive marker low-passed by a Gaussian of sigma (units of s)
// covering   the naive marker in the grey material, under a thin layer of the
//            white one; the layer's optics are the virtual rig's business
//            (app/render/scene_object.hpp), what is printed is sharp grey
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "app/markers/layout.hpp"
#include "app/markers/marker_geometry.hpp"

namespace fabmark::markers {

// The blur today's smoothing prints with (units of s); section 3.2.1 asks for the
// largest blur still detectable, which a caller may pass instead.
constexpr double kDefaultSmoothingSigmaS = 0.04;

struct PrintedMarker {
  double reflectance = kNaiveMarkerReflectance;  // of the dark parts, relative to the background
  double blur_sigma_s = 0;                       // Gaussian edge blur, units of s
};

constexpr PrintedMarker printed_marker(Appearance a, double smoothing_sigma_s = kDefaultSmoothingSigmaS) noexcept {
  PrintedMarker p;
  if (a == Appearance::smoothing) p.blur_sigma_s = smoothing_sigma_s;
  return p;
}

// Marker `m`'s frame as marker_coordinates() reads it, converted once: the same
// test and the same (a, b), bit for bit, without the per-call bitangent and
// conversions (a renderer asks it for several samples of every marked pixel).
struct MarkerFrame {
  Eigen::Vector3f centre, tangent, bitangent, normal;
  double size = 10.0;
  float reach = 0;  // how far from the centre the texture square reaches (its half-diagonal), mm

  explicit MarkerFrame(const MarkerPlacement& m)
      : centre(m.centre.cast<float>()),
        tangent(m.tangent.cast<float>()),
        bitangent(m.bitangent().cast<float>()),
        normal(m.normal.cast<float>()),
        size(m.size),
        reach(static_cast<float>(MarkerTexture::kExtent * 1.4143 * m.size)) {}
};

// Whether marker `m`'s texture square covers `p` (model frame) on the side it is
// printed on, and if so its texture coordinates (a, b) in units of s.
inline bool marker_coordinates(const MarkerFrame& m, const Eigen::Vector3f& p, double& a, double& b) noexcept {
  const Eigen::Vector3f rel = p - m.centre;
  a = rel.dot(m.tangent) / m.size;
  b = rel.dot(m.bitangent) / m.size;
  if (std::abs(a) >= MarkerTexture::kExtent || std::abs(b) >= MarkerTexture::kExtent) return false;
  // Only the side of the surface the marker is printed on (not the back of a thin part).
  return std::abs(rel.dot(m.normal)) <= 0.25 * m.size;
}

inline bool marker_coordinates(const MarkerPlacement& m, const Eigen::Vector3f& p, double& a, double& b) noexcept {
  return marker_coordinates(MarkerFrame(m), p, a, b);
}

// Printed reflectance of marker `m` at `p` (1 = background): the texture sampled
// at the point's projection on the marker's tangent plane.
inline float marker_reflectance_at(const MarkerPlacement& m, const MarkerTexture& texture,
                                   const Eigen::Vector3f& p) noexcept {
  double a = 0, b = 0;
  return marker_coordinates(m, p, a, b) ? texture.sample(a, b) : 1.0f;
}

}  // namespace fabmark::markers
