// SPDX-License-Identifier: MIT
#include "app/render/scene_object.hpp"

#include <algorithm>

namespace fabmark::render {

AppearanceOptics AppearanceOptics::of(markers::Appearance a, double smoothing_sigma_s) {
  // What is printed is markers::printed_marker's; covering's layer changes how it looks.
  const markers::PrintedMarker printed = markers::printed_marker(a, smoothing_sigma_s);
  AppearanceOptics o;
  o.ir_reflectance = o.visible_reflectance = printed.reflectance;
  o.ir_blur_s = o.visible_blur_s = printed.blur_sigma_s;
  switch (a) {
    case markers::Appearance::naive:
    case markers::Appearance::smoothing: break;
    case markers::Appearance::covering:
      o.ir_reflectance = 0.45;
      o.ir_blur_s = 0.03;
      o.visible_reflectance = 0.88;
      o.visible_blur_s = 0.10;
      break;
  }
  return o;
}

AppearanceOptics AppearanceOptics::printed_by(const markers::PrintModel& printer) const noexcept {
  AppearanceOptics o = *this;
  o.ir_reflectance = printer.reflectance(ir_reflectance);
  o.visible_reflectance = printer.reflectance(visible_reflectance);
  o.ir_blur_s = printer.blur_s(ir_blur_s);
  o.visible_blur_s = printer.blur_s(visible_blur_s);
  return o;
}

SceneObject::SceneObject(geometry::TriangleMesh mesh, markers::MarkerLayout layout, markers::Appearance appearance,
                         double smoothing_sigma_s, const markers::PrintModel& printer)
    : mesh_(std::move(mesh)),
      layout_(std::move(layout)),
      appearance_(appearance),
      smoothing_sigma_s_(smoothing_sigma_s),
      printer_(printer),
      ir_texture_(AppearanceOptics::of(appearance, smoothing_sigma_s).printed_by(printer).ir_reflectance,
                  AppearanceOptics::of(appearance, smoothing_sigma_s).printed_by(printer).ir_blur_s),
      visible_texture_(AppearanceOptics::of(appearance, smoothing_sigma_s).printed_by(printer).visible_reflectance,
                       AppearanceOptics::of(appearance, smoothing_sigma_s).printed_by(printer).visible_blur_s) {
  if (mesh_.normals.size() != mesh_.vertices.size()) mesh_.compute_vertex_normals();
  if (layout_.distances.rows() != static_cast<Eigen::Index>(layout_.markers.size())) layout_.compute_distances();
  frames_.reserve(layout_.markers.size());
  for (const auto& m : layout_.markers) frames_.emplace_back(m);
  // A marker touches a triangle if the triangle comes within the texture's square
  // (half-diagonal kExtent * sqrt(2) * s) of its centre; bounding-sphere test.
  const auto n = mesh_.triangles.size();
  std::vector<std::vector<std::uint32_t>> lists(n);
  for (std::uint32_t m = 0; m < layout_.markers.size(); ++m) {
    const auto& mk = layout_.markers[m];
    const double reach = markers::MarkerTexture::kExtent * 1.4143 * mk.size;
    const Eigen::Vector3f c = mk.centre.cast<float>();
    for (std::uint32_t t = 0; t < n; ++t) {
      const auto& tri = mesh_.triangles[t];
      const Eigen::Vector3f a = mesh_.vertices[tri[0]], b = mesh_.vertices[tri[1]], d = mesh_.vertices[tri[2]];
      const Eigen::Vector3f centroid = (a + b + d) / 3.0f;
      const float radius = std::max({(a - centroid).norm(), (b - centroid).norm(), (d - centroid).norm()});
      if ((centroid - c).norm() <= reach + radius) lists[t].push_back(m);
    }
  }
  marker_offset_.assign(n + 1, 0);
  for (std::size_t t = 0; t < n; ++t)
    marker_offset_[t + 1] = marker_offset_[t] + static_cast<std::uint32_t>(lists[t].size());
  marker_index_.reserve(marker_offset_[n]);
  for (const auto& l : lists) marker_index_.insert(marker_index_.end(), l.begin(), l.end());
}

}  // namespace fabmark::render
