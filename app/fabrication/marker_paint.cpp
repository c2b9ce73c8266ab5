// SPDX-License-Identifier: MIT
#include "app/fabrication/marker_paint.hpp"

#include <algorithm>
#include <cmath>

#include "app/markers/printed_marker.hpp"

namespace fabmark::fabrication {

// A texture of reflectance 0 has 1 - darkness as its value: the darkness map.
MarkerPaint::MarkerPaint(const markers::MarkerLayout& layout, const markers::PrintedMarker& printed)
    : MarkerPaint(layout, std::vector<markers::PrintedMarker>(layout.markers.size(), printed)) {}

MarkerPaint::MarkerPaint(const markers::MarkerLayout& layout, std::vector<markers::PrintedMarker> per_marker)
    : layout_(layout), printed_(std::move(per_marker)) {
  printed_.resize(layout_.markers.size());
  std::vector<double> sigmas;
  for (const auto& p : printed_) {
    auto it = std::find(sigmas.begin(), sigmas.end(), p.blur_sigma_s);
    if (it == sigmas.end()) {
      sigmas.push_back(p.blur_sigma_s);
      coverage_.emplace_back(0.0, p.blur_sigma_s);
      it = sigmas.end() - 1;
    }
    texture_of_.push_back(static_cast<std::size_t>(it - sigmas.begin()));
  }
}

double MarkerPaint::reach_mm(std::size_t m) const {
  const double s = layout_.markers[m].size;
  return std::min(markers::MarkerTexture::kExtent, markers::kRingOuter + 3 * printed_[m].blur_sigma_s) * s;
}

float MarkerPaint::darkness_at(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                               std::span<const std::uint32_t> candidates) const {
  float coverage = 1.0f;
  auto visit = [&](std::size_t m) {
    const auto& mk = layout_.markers[m];
    const auto reach = static_cast<float>(reach_mm(m));
    if ((p - mk.centre.cast<float>()).squaredNorm() > 2 * reach * reach) return;  // the texture square's corner
    if (n.dot(mk.normal.cast<float>()) < kMinFacing) return;
    coverage = std::min(coverage, markers::marker_reflectance_at(mk, coverage_[texture_of_[m]], p));
  };
  if (candidates.empty()) {
    for (std::size_t m = 0; m < layout_.markers.size(); ++m) visit(m);
  } else {
    for (const std::uint32_t m : candidates) visit(m);
  }
  return std::clamp(1.0f - coverage, 0.0f, 1.0f);
}

Rgb mix_colour(const Rgb& background, const Rgb& marker, float darkness) noexcept {
  Rgb out{};
  for (int c = 0; c < 3; ++c) {
    const float v = static_cast<float>(background[c]) * (1 - darkness) + static_cast<float>(marker[c]) * darkness;
    out[c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  return out;
}

}  // namespace fabmark::fabrication
