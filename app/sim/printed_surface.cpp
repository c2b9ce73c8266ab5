// SPDX-License-Identifier: MIT
#include "app/sim/printed_surface.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "app/compensation/texture_file.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/image/image_io.hpp"

namespace fabmark::sim {

Result<PrintedSurface> PrintedSurface::textured(const geometry::TriangleMesh& mesh, const cv::Mat& image,
                                                const std::string& name) {
  if (mesh.corner_uvs.size() != mesh.triangles.size())
    return Status::error(ErrorCode::invalid_argument, "%s: the mesh has no texture coordinates", name.c_str());
  auto pyramid = compensation::MipPyramid::build(image, name.c_str());
  if (!pyramid) return pyramid.status();
  PrintedSurface s;
  s.image_ = std::make_shared<const compensation::MipPyramid>(std::move(*pyramid));
  s.uvs_ = compensation::TriangleUvs(mesh);
  return s;
}

Result<PrintedSurface> PrintedSurface::vertex_coloured(const geometry::TriangleMesh& mesh, const std::string& name) {
  if (mesh.colours.size() != mesh.vertices.size())
    return Status::error(ErrorCode::invalid_argument, "%s: the mesh has no per-vertex colours", name.c_str());
  PrintedSurface s;
  // The barycentric coordinates of a point are the UVs of a map that puts each
  // triangle's corners at (0, 0), (1, 0), (0, 1).
  geometry::TriangleMesh corners = mesh;
  corners.corner_uvs.assign(mesh.triangles.size(),
                            {Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0), Eigen::Vector2f(0, 1)});
  s.uvs_ = compensation::TriangleUvs(corners);
  for (const auto& t : mesh.triangles) {
    std::array<float, 3> grey{};
    for (int k = 0; k < 3; ++k) {
      const auto& c = mesh.colours[t[static_cast<std::size_t>(k)]];
      grey[static_cast<std::size_t>(k)] = (static_cast<float>(c[0]) + c[1] + c[2]) / (3 * 255.f);
    }
    s.corner_grey_.push_back(grey);
  }
  return s;
}

PrintedSurface PrintedSurface::inlaid(std::shared_ptr<const InlaidPrint> print) {
  PrintedSurface s;
  s.inlaid_ = std::move(print);
  return s;
}

float PrintedSurface::reflectance(const render::SurfaceBuffer& view, std::size_t i) const noexcept {
  const auto t = static_cast<std::size_t>(view.triangle[i]);
  const Eigen::Vector3f& p = view.point_model[i];
  // The footprint: the step to the right and the lower neighbour on the surface,
  // continued through this triangle's plane (a neighbour off the object, or on
  // the image border, is replaced by the one on the other side).
  const auto w = static_cast<std::size_t>(view.width), n = view.triangle.size();
  const auto step = [&](std::size_t next, std::size_t prev, bool next_ok, bool prev_ok) -> Eigen::Vector3f {
    if (next_ok && view.covered(next)) return view.point_model[next] - p;
    if (prev_ok && view.covered(prev)) return p - view.point_model[prev];
    return Eigen::Vector3f::Zero();
  };
  const std::size_t x = i % w;
  const Eigen::Vector3f dx = step(i + 1, i - 1, x + 1 < w, x > 0);
  const Eigen::Vector3f dy = step(i + w, i - w, i + w < n, i >= w);
  // 3 x 3 points over the pixel's footprint, as the analytic markers are
  // supersampled (render/surface_renderer.hpp): each a bilinear read of the image
  // at the level of a third of the footprint, or the corners' grey interpolated.
  float sum = 0;
  if (image_) {
    const Eigen::Vector2f uv = uvs_.uv(t, p);
    const Eigen::Vector2f size(static_cast<float>(image_->width(0)), static_cast<float>(image_->height(0)));
    const float texels = std::max((uvs_.uv(t, p + dx) - uv).cwiseProduct(size).norm(),
                                  (uvs_.uv(t, p + dy) - uv).cwiseProduct(size).norm()) /
                         3;
    const float lod = texels > 1 ? std::log2(texels) : 0.f;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) sum += image_->sample(uvs_.uv(t, p + (a / 3.f) * dx + (b / 3.f) * dy), lod).mean();
    return sum / 9;
  }
  const std::array<float, 3>& g = corner_grey_[t];
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b) {
      const Eigen::Vector2f bc = uvs_.uv(t, p + (a / 3.f) * dx + (b / 3.f) * dy);
      sum += std::clamp(g[0] * (1 - bc.x() - bc.y()) + g[1] * bc.x() + g[2] * bc.y(), 0.f, 1.f);
    }
  return sum / 9;
}

void PrintedSurface::paint(render::SurfaceBuffer& view) const {
  for (int y = view.roi_y0; y < view.roi_y1; ++y)
    for (int x = view.roi_x0; x < view.roi_x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(view.width) + x;
      if (!view.covered(i)) continue;
      if (inlaid_) {
        const Eigen::Vector2f r = inlaid_->reflectance(view.point_model[i], static_cast<std::size_t>(view.triangle[i]));
        view.albedo_ir[i] = r.x();
        view.albedo_visible[i] = r.y();
        continue;
      }
      if (static_cast<std::size_t>(view.triangle[i]) >= uvs_.size()) continue;
      const float r = reflectance(view, i);
      view.albedo_ir[i] = r;
      view.albedo_visible[i] = r;
    }
}

Result<PrintedObject> read_printed_object(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".stl") {
    auto bodies = read_dual_bodies(path);
    if (!bodies) return bodies.status();
    PrintedObject o;
    o.mesh = std::move(bodies->outer);
    auto print = InlaidPrint::create(o.mesh, std::move(bodies->inlays), InlayOptics::covering(bodies->cover_mm));
    if (!print) return print.status();
    o.surface = std::make_shared<const PrintedSurface>(PrintedSurface::inlaid(std::move(*print)));
    return o;
  }
  auto mesh = geometry::read_mesh(path);
  if (!mesh) return mesh.status();
  PrintedObject o;
  o.mesh = std::move(*mesh);
  if (!o.mesh.colours.empty()) {
    auto s = PrintedSurface::vertex_coloured(o.mesh, path);
    if (!s) return s.status();
    o.surface = std::make_shared<const PrintedSurface>(std::move(*s));
    return o;
  }
  auto image_path = compensation::texture_image_path(path);
  if (!image_path) return image_path.status();
  auto image = image::read_image(*image_path);
  if (!image) return image.status();
  auto s = PrintedSurface::textured(o.mesh, *image, *image_path);
  if (!s) return s.status();
  o.surface = std::make_shared<const PrintedSurface>(std::move(*s));
  return o;
}

}  // namespace fabmark::sim
