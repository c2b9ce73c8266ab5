// SPDX-License-Identifier: MIT
#include "app/compensation/target_appearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "app/compensation/reflectance_atlas.hpp"

namespace fabmark::compensation {
namespace {

// log2 of a pixel's footprint in level-0 texels (OpenGL's rho): the longer of the
// UV steps to the next pixel across and down. Each step is to the neighbour after
// when it is on the same triangle (most pixels: one UV evaluation an axis), else
// to the one before when that is, else the shorter of the two: at a silhouette
// one side may see a surface far behind, and the near side is on this surface.
// The neighbours' points go through this pixel's triangle's map, so a seam or an
// edge between triangles does not break the step. No neighbour on the object:
// magnified (level 0).
float level_of_detail(const ModelView& view, const TriangleUvs& uvs, std::size_t t, int x, int y,
                      const Eigen::Vector2f& uv, const Eigen::Vector2f& texels) noexcept {
  const auto w = static_cast<std::size_t>(view.width);
  const std::size_t i = static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x);
  const auto tri = static_cast<std::int32_t>(t);
  const auto step2 = [&](std::size_t j) {
    return (uvs.uv(t, view.point_model[j]) - uv).cwiseProduct(texels).squaredNorm();
  };
  const auto axis = [&](bool has_before, std::size_t before, bool has_after, std::size_t after) {
    if (has_after && view.triangle[after] == tri) return step2(after);
    if (has_before && view.triangle[before] == tri) return step2(before);
    float best = std::numeric_limits<float>::infinity();
    if (has_after && view.triangle[after] >= 0) best = step2(after);
    if (has_before && view.triangle[before] >= 0) best = std::min(best, step2(before));
    return best;
  };
  const float across = axis(x > 0, i - 1, x + 1 < view.width, i + 1);
  const float down = axis(y > 0, i - w, y + 1 < view.height, i + w);
  float rho2 = 0;
  if (std::isfinite(across)) rho2 = across;
  if (std::isfinite(down)) rho2 = std::max(rho2, down);
  return rho2 > 0 ? 0.5f * std::log2(rho2) : 0.f;
}

}  // namespace

Status render_target(const ModelView& view, const geometry::PinholeCamera& camera, const SurfaceTexture& texture,
                     const SurfaceKeying& keying, cv::Mat& target, cv::Mat& distance_mm, cv::Mat& keys,
                     const TargetSources& sources, cv::Rect* written) {
  const auto n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height);
  if (view.width != camera.width || view.height != camera.height || view.triangle.size() != n ||
      view.distance_mm.size() != n || view.point_model.size() != n || view.normal_cam.size() != n) {
    return Status::error(ErrorCode::invalid_argument, "target: model view %dx%d (%zu entries) for a %dx%d camera",
                         view.width, view.height, view.triangle.size(), camera.width, camera.height);
  }
  const MipPyramid* image = nullptr;
  if (texture.image >= 0) {
    image = sources.images != nullptr ? sources.images->at(texture.image) : nullptr;
    if (image == nullptr)
      return Status::error(ErrorCode::invalid_argument, "target: image texture slot %d is not loaded", texture.image);
    if (sources.uvs == nullptr || !sources.uvs->has_uvs())
      return Status::error(ErrorCode::invalid_argument, "target: %s: the mesh has no texture coordinates",
                           sources.images->image_path(texture.image));
  }
  const Eigen::Vector2f texels =
      image != nullptr ? Eigen::Vector2f(static_cast<float>(image->width(0)), static_cast<float>(image->height(0)))
                       : Eigen::Vector2f::Zero();
  const Eigen::Vector3f viewer =
      sources.camera_from_rig.apply(Eigen::Vector3d(texture.viewer_mm[0], texture.viewer_mm[1], texture.viewer_mm[2]))
          .cast<float>();
  const cv::Size size(view.width, view.height);
  const cv::Rect whole(0, 0, view.width, view.height);
  // Only where this view's surface or the last one's can be, when both are known on
  // outputs that keep their buffers; else everything.
  const bool kept = written != nullptr && target.size() == size && target.type() == CV_8UC3 &&
                    distance_mm.size() == size && distance_mm.type() == CV_32F && keys.size() == size &&
                    keys.type() == CV_32S && !view.cover.empty();
  const cv::Rect cover = view.cover & whole;
  const cv::Rect area = !kept ? whole : written->empty() ? cover : ((*written & whole) | cover);
  target.create(view.height, view.width, CV_8UC3);
  distance_mm.create(view.height, view.width, CV_32F);
  keys.create(view.height, view.width, CV_32S);
  if (written != nullptr) *written = view.cover.empty() ? whole : cover;
  for (int y = area.y; y < area.y + area.height; ++y) {
    auto* t = target.ptr<std::uint8_t>(y);
    auto* d = distance_mm.ptr<float>(y);
    auto* k = keys.ptr<std::int32_t>(y);
    for (int x = area.x; x < area.x + area.width; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(view.width) + static_cast<std::size_t>(x);
      if (view.triangle[i] < 0) {
        t[3 * x] = t[3 * x + 1] = t[3 * x + 2] = 0;
        d[x] = std::numeric_limits<float>::infinity();
        k[x] = 0;
        continue;
      }
      Eigen::Vector3f c;
      const auto tri = static_cast<std::size_t>(view.triangle[i]);
      if (image != nullptr && tri < sources.uvs->size()) {
        const Eigen::Vector2f uv = sources.uvs->uv(tri, view.point_model[i]);
        c = texture.in_range(image->sample(uv, level_of_detail(view, *sources.uvs, tri, x, y, uv, texels)));
      } else if (image != nullptr) {
        c = Eigen::Vector3f::Constant(texture.low);  // a triangle the mesh does not have: a bug upstream
      } else {
        c = texture.colour(view.point_model[i]);
      }
      if (texture.specular > 0) {
        const std::optional<Eigen::Vector3d> ray = view.rays.size() == n
                                                       ? std::optional<Eigen::Vector3d>(view.rays[i].cast<double>())
                                                       : camera.ray(Eigen::Vector2d(x, y));
        if (ray) {
          // Blinn-Phong: the light (the projector, at the optical centre) is along
          // -ray; the half vector of light and eye. Without a viewer the eye is at
          // the light and the half vector is the view vector.
          const Eigen::Vector3f to_light = -ray->cast<float>();
          const Eigen::Vector3f& normal = view.normal_cam[i];
          Eigen::Vector3f half = to_light;
          bool seen = true;
          if (texture.has_viewer) {
            const Eigen::Vector3f to_eye = (viewer - view.distance_mm[i] * ray->cast<float>()).normalized();
            seen = normal.dot(to_eye) > 0;  // the eye sees this side of the surface
            half = (to_light + to_eye).normalized();
          }
          const float cos_h = seen ? std::max(0.f, normal.dot(half)) : 0.f;
          c += Eigen::Vector3f::Constant(texture.specular * std::pow(cos_h, texture.shininess));
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        t[3 * x + ch] = static_cast<std::uint8_t>(std::clamp(c[ch] * 255.f + 0.5f, 0.f, 255.f));
      }
      d[x] = view.distance_mm[i];
      k[x] = static_cast<std::int32_t>(surface_key(view.point_model[i], keying.origin, keying.voxel_mm, keying.object));
    }
  }
  return Status::ok();
}

cv::Rect surface_roi(const cv::Mat& distance_mm, std::span<const std::int32_t> projector_of_camera, int projector_width,
                     int margin) noexcept {
  return surface_roi(distance_mm, projector_of_camera, projector_width, {}, margin);
}

cv::Rect surface_roi(const cv::Mat& distance_mm, std::span<const std::int32_t> projector_of_camera, int projector_width,
                     std::span<ColumnSpan> rows, int margin, cv::Rect scan) noexcept {
  constexpr int kNone = std::numeric_limits<int>::max();
  for (auto& r : rows) r = ColumnSpan{kNone, -1};  // min and max of the columns met, as x0 and x1 - 1
  int x0 = kNone, y0 = x0, x1 = -1, y1 = -1;
  const auto height = static_cast<int>(rows.size());
  const cv::Rect image(0, 0, distance_mm.cols, distance_mm.rows);
  const cv::Rect area = scan.empty() ? image : (scan & image);
  for (int y = area.y; y < area.y + area.height; ++y) {
    const auto* d = distance_mm.ptr<float>(y);
    for (int x = area.x; x < area.x + area.width; ++x) {
      if (!(d[x] < std::numeric_limits<float>::infinity())) continue;
      const std::int32_t p =
          projector_of_camera[static_cast<std::size_t>(y) * static_cast<std::size_t>(distance_mm.cols) +
                              static_cast<std::size_t>(x)];
      if (p < 0) continue;
      const int px = p % projector_width, py = p / projector_width;
      x0 = std::min(x0, px);
      y0 = std::min(y0, py);
      x1 = std::max(x1, px);
      y1 = std::max(y1, py);
      if (py < height) {
        ColumnSpan& r = rows[static_cast<std::size_t>(py)];
        r.x0 = std::min(r.x0, px);
        r.x1 = std::max(r.x1, px);
      }
    }
  }
  if (!rows.empty()) {
    // Widen each row's columns by the margin and take in the rows within the
    // margin above and below, as the rectangle does: a projector pixel's own camera
    // pixel can lie a pixel or two from the camera pixels that map onto it. In
    // place, with the last 2 * margin + 1 raw rows in a fixed ring (no allocation).
    const auto merge = [](ColumnSpan& into, const ColumnSpan& from) {
      into.x0 = std::min(into.x0, from.x0);
      into.x1 = std::max(into.x1, from.x1);
    };
    constexpr int kMaxWindow = 17;
    const int m = std::clamp(margin, 0, (kMaxWindow - 1) / 2);
    ColumnSpan ring[kMaxWindow];
    const int window = 2 * m + 1;
    for (int y = 0; y < height + m; ++y) {
      if (y < height) ring[y % window] = rows[static_cast<std::size_t>(y)];  // raw span of row y
      const int out = y - m;  // rows [out - m, out + m] are in the ring now
      if (out < 0) continue;
      ColumnSpan hull{kNone, -1};
      for (int k = std::max(0, out - m); k <= std::min(height - 1, out + m); ++k) merge(hull, ring[k % window]);
      rows[static_cast<std::size_t>(out)] =
          hull.x1 < 0 ? ColumnSpan{} : ColumnSpan{std::max(0, hull.x0 - m), std::min(projector_width, hull.x1 + 1 + m)};
    }
  }
  if (x1 < 0) return {};
  return {x0 - margin, y0 - margin, x1 - x0 + 1 + 2 * margin, y1 - y0 + 1 + 2 * margin};
}

}  // namespace fabmark::compensation
