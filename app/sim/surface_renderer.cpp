// SPDX-License-Identifier: MIT
#include "app/sim/surface_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fabmark::sim {
namespace {

constexpr float kNearMm = 1.0f;

inline float edge(float ax, float ay, float bx, float by, float px, float py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

}  // namespace

SurfaceRenderer::SurfaceRenderer(const geometry::PinholeCamera& camera) : camera_(camera) {
  const int w = camera.width, h = camera.height;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  rays_.resize(n);
  std::vector<Eigen::Vector2d> ideal(n);
  double minx = 1e30, miny = 1e30, maxx = -1e30, maxy = -1e30;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const auto xn = camera.pixel_to_normalized({static_cast<double>(x), static_cast<double>(y)});
      // Where the lens model is not invertible the pixel sees nothing (flagged by a NaN).
      const Eigen::Vector2d v = xn ? *xn : Eigen::Vector2d(std::nan(""), std::nan(""));
      rays_[i] = Eigen::Vector3d(v.x(), v.y(), 1.0).normalized().cast<float>();
      ideal[i] = {camera.fx * v.x() + camera.cx, camera.fy * v.y() + camera.cy};
      if (xn) {
        minx = std::min(minx, ideal[i].x());
        maxx = std::max(maxx, ideal[i].x());
        miny = std::min(miny, ideal[i].y());
        maxy = std::max(maxy, ideal[i].y());
      }
    }
  }
  ideal_x0_ = std::floor(minx) - 2;
  ideal_y0_ = std::floor(miny) - 2;
  ideal_w_ = static_cast<int>(std::ceil(maxx - ideal_x0_)) + 3;
  ideal_h_ = static_cast<int>(std::ceil(maxy - ideal_y0_)) + 3;
  ideal_index_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!ideal[i].allFinite()) {
      ideal_index_[i] = -1;
      continue;
    }
    const int ix = static_cast<int>(std::lround(ideal[i].x() - ideal_x0_));
    const int iy = static_cast<int>(std::lround(ideal[i].y() - ideal_y0_));
    ideal_index_[i] = iy * ideal_w_ + ix;
  }
  zbuffer_.resize(static_cast<std::size_t>(ideal_w_) * ideal_h_);
  ideal_triangle_.resize(zbuffer_.size());
}

void SurfaceRenderer::rasterize(const SceneObject& object, const geometry::RigidTransform& pose) {
  const auto& mesh = object.mesh();
  std::fill(zbuffer_.begin(), zbuffer_.end(), 0.0f);
  std::fill(ideal_triangle_.begin(), ideal_triangle_.end(), -1);
  cam_vertices_.resize(mesh.vertices.size());
  const Eigen::Matrix3f r = pose.R.cast<float>();
  const Eigen::Vector3f t = pose.t.cast<float>();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) cam_vertices_[i] = r * mesh.vertices[i] + t;
  const auto fx = static_cast<float>(camera_.fx), fy = static_cast<float>(camera_.fy);
  const auto cx = static_cast<float>(camera_.cx - ideal_x0_), cy = static_cast<float>(camera_.cy - ideal_y0_);
  for (std::size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const auto& tri = mesh.triangles[ti];
    const Eigen::Vector3f& a = cam_vertices_[tri[0]];
    const Eigen::Vector3f& b = cam_vertices_[tri[1]];
    const Eigen::Vector3f& c = cam_vertices_[tri[2]];
    if (a.z() < kNearMm || b.z() < kNearMm || c.z() < kNearMm) continue;
    // Back faces cannot be seen on a closed mesh.
    if ((b - a).cross(c - a).dot(a) >= 0) continue;
    const float ax = fx * a.x() / a.z() + cx, ay = fy * a.y() / a.z() + cy;
    const float bx = fx * b.x() / b.z() + cx, by = fy * b.y() / b.z() + cy;
    const float qx = fx * c.x() / c.z() + cx, qy = fy * c.y() / c.z() + cy;
    const float area = edge(ax, ay, bx, by, qx, qy);
    if (std::abs(area) < 1e-9f) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, qx}))));
    const int x1 = std::min(ideal_w_ - 1, static_cast<int>(std::ceil(std::max({ax, bx, qx}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, qy}))));
    const int y1 = std::min(ideal_h_ - 1, static_cast<int>(std::ceil(std::max({ay, by, qy}))));
    if (x0 > x1 || y0 > y1) continue;
    const float inv_area = 1.0f / area;
    const float iza = 1.0f / a.z(), izb = 1.0f / b.z(), izc = 1.0f / c.z();
    for (int y = y0; y <= y1; ++y) {
      const float py = static_cast<float>(y);
      float* zrow = zbuffer_.data() + static_cast<std::size_t>(y) * ideal_w_;
      std::int32_t* trow = ideal_triangle_.data() + static_cast<std::size_t>(y) * ideal_w_;
      for (int x = x0; x <= x1; ++x) {
        const float px = static_cast<float>(x);
        const float w0 = edge(bx, by, qx, qy, px, py) * inv_area;
        const float w1 = edge(qx, qy, ax, ay, px, py) * inv_area;
        const float w2 = 1.0f - w0 - w1;
        // Small negative tolerance closes cracks between neighbours; the exact
        // ray-plane intersection later makes the choice harmless.
        if (w0 < -1e-4f || w1 < -1e-4f || w2 < -1e-4f) continue;
        const float iz = w0 * iza + w1 * izb + w2 * izc;  // 1/z is affine in screen space
        if (iz > zrow[x]) {
          zrow[x] = iz;
          trow[x] = static_cast<std::int32_t>(ti);
        }
      }
    }
  }
}

void SurfaceRenderer::render(const SceneObject& object, const geometry::RigidTransform& pose, SurfaceBuffer& out) {
  if (out.width != camera_.width || out.height != camera_.height) out.resize(camera_.width, camera_.height);
  rasterize(object, pose);
  const auto& mesh = object.mesh();
  const Eigen::Matrix3f rt = pose.R.transpose().cast<float>();
  const Eigen::Matrix3f r = pose.R.cast<float>();
  const Eigen::Vector3f t = pose.t.cast<float>();
  const std::size_t n = rays_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t j = ideal_index_[i];
    const std::int32_t ti = j >= 0 ? ideal_triangle_[static_cast<std::size_t>(j)] : -1;
    out.triangle[i] = ti;
    if (ti < 0) {
      out.depth[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    const auto& tri = mesh.triangles[static_cast<std::size_t>(ti)];
    const Eigen::Vector3f& a = cam_vertices_[tri[0]];
    const Eigen::Vector3f e1 = cam_vertices_[tri[1]] - a, e2 = cam_vertices_[tri[2]] - a;
    const Eigen::Vector3f nf = e1.cross(e2);
    const Eigen::Vector3f& d = rays_[i];
    const float denom = nf.dot(d);
    if (std::abs(denom) < 1e-12f) {
      out.triangle[i] = -1;
      out.depth[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    const float dist = nf.dot(a) / denom;
    const Eigen::Vector3f x = dist * d;
    // Barycentrics of x in the triangle (may fall slightly outside at edges).
    const Eigen::Vector3f p = x - a;
    const float d00 = e1.dot(e1), d01 = e1.dot(e2), d11 = e2.dot(e2), d20 = p.dot(e1), d21 = p.dot(e2);
    const float den = d00 * d11 - d01 * d01;
    const float v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den, u = 1.0f - v - w;
    const Eigen::Vector3f n_model =
        (u * mesh.normals[tri[0]] + v * mesh.normals[tri[1]] + w * mesh.normals[tri[2]]).normalized();
    Eigen::Vector3f n_cam = r * n_model;
    if (n_cam.dot(d) > 0) n_cam = nf.normalized();  // grazing: the face normal faces us (back faces culled)
    out.depth[i] = x.z();
    out.distance[i] = dist;
    out.point_model[i] = rt * (x - t);
    out.normal_cam[i] = n_cam;
    out.cos_incidence[i] = std::max(0.0f, -n_cam.dot(d));
    out.albedo_ir[i] = 1.0f;
    out.albedo_visible[i] = 1.0f;
  }
  shade_markers(object, pose, out);
}

void SurfaceRenderer::shade_markers(const SceneObject& object, const geometry::RigidTransform& pose,
                                    SurfaceBuffer& out) const {
  const int w = out.width, h = out.height;
  const Eigen::Matrix3f rt = pose.R.transpose().cast<float>();
  const auto& markers = object.layout().markers;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const std::int32_t ti = out.triangle[i];
      if (ti < 0) continue;
      const auto near = object.markers_near(static_cast<std::uint32_t>(ti));
      if (near.empty()) continue;
      // Surface point of a neighbouring pixel's ray on this pixel's tangent plane:
      // the columns of d(point)/d(pixel) for the 3 x 3 supersampling.
      const Eigen::Vector3f n = out.normal_cam[i];
      const Eigen::Vector3f x_cam = out.distance[i] * rays_[i];
      auto on_plane = [&](std::size_t k) -> Eigen::Vector3f {
        const float den = n.dot(rays_[k]);
        return std::abs(den) > 1e-6f ? Eigen::Vector3f(rays_[k] * (n.dot(x_cam) / den)) : x_cam;
      };
      const std::size_t ix = x + 1 < w ? i + 1 : i - 1;
      const std::size_t iy = y + 1 < h ? i + static_cast<std::size_t>(w) : i - static_cast<std::size_t>(w);
      const float sx = x + 1 < w ? 1.0f : -1.0f, sy = y + 1 < h ? 1.0f : -1.0f;
      const Eigen::Vector3f jx = rt * ((on_plane(ix) - x_cam) * sx), jy = rt * ((on_plane(iy) - x_cam) * sy);
      float ir = 0, vis = 0;
      constexpr int kSub = 3;
      for (int sy_i = 0; sy_i < kSub; ++sy_i) {
        for (int sx_i = 0; sx_i < kSub; ++sx_i) {
          const float ox = (static_cast<float>(sx_i) + 0.5f) / kSub - 0.5f;
          const float oy = (static_cast<float>(sy_i) + 0.5f) / kSub - 0.5f;
          const Eigen::Vector3f p = out.point_model[i] + ox * jx + oy * jy;
          float ir_s = 1.0f, vis_s = 1.0f;
          for (const std::uint32_t m : near) {
            const auto& mk = markers[m];
            const Eigen::Vector3f rel = p - mk.centre.cast<float>();
            const double a = rel.dot(mk.tangent.cast<float>()) / mk.size;
            const double b = rel.dot(mk.bitangent().cast<float>()) / mk.size;
            if (std::abs(a) >= markers::MarkerTexture::kExtent || std::abs(b) >= markers::MarkerTexture::kExtent) {
              continue;
            }
            // Only the side of the surface the marker is printed on.
            if (std::abs(rel.dot(mk.normal.cast<float>())) > 0.25 * mk.size) continue;
            ir_s = std::min(ir_s, object.ir_texture().sample(a, b));
            vis_s = std::min(vis_s, object.visible_texture().sample(a, b));
          }
          ir += ir_s;
          vis += vis_s;
        }
      }
      out.albedo_ir[i] = ir / (kSub * kSub);
      out.albedo_visible[i] = vis / (kSub * kSub);
    }
  }
}

}  // namespace fabmark::sim
