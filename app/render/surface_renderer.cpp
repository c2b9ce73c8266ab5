// SPDX-License-Identifier: MIT
#include "app/render/surface_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "app/markers/printed_marker.hpp"

namespace fabmark::render {
namespace {

constexpr float kNearMm = 1.0f;

inline float edge(float ax, float ay, float bx, float by, float px, float py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

}  // namespace

SurfaceRenderer::SurfaceRenderer(const geometry::PinholeCamera& camera, MarkerShading shading)
    : camera_(camera), shading_{shading.infrared, std::max(1, shading.supersample), shading.visible} {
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
  for (int y = 0; y + 1 < h; ++y) {
    for (int x = 0; x + 1 < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const float dx = (rays_[i + 1] - rays_[i]).norm(), dy = (rays_[i + w] - rays_[i]).norm();
      if (std::isfinite(dx)) ray_step_ = std::max(ray_step_, dx);
      if (std::isfinite(dy)) ray_step_ = std::max(ray_step_, dy);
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
  zbuffer_.assign(static_cast<std::size_t>(ideal_w_) * ideal_h_, 0.0f);
  ideal_triangle_.assign(zbuffer_.size(), -1);
  row_ideal_min_.assign(h, 1 << 30);
  row_ideal_max_.assign(h, -1);
  col_ideal_min_.assign(w, 1 << 30);
  col_ideal_max_.assign(w, -1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::int32_t j = ideal_index_[static_cast<std::size_t>(y) * w + x];
      if (j < 0) continue;
      const int iy = j / ideal_w_, ix = j % ideal_w_;
      row_ideal_min_[y] = std::min(row_ideal_min_[y], iy);
      row_ideal_max_[y] = std::max(row_ideal_max_[y], iy);
      col_ideal_min_[x] = std::min(col_ideal_min_[x], ix);
      col_ideal_max_[x] = std::max(col_ideal_max_[x], ix);
    }
  }
}

void SurfaceRenderer::rasterize(const SceneObject& object, const geometry::RigidTransform& pose) {
  const auto& mesh = object.mesh();
  // Clear only what the last frame wrote.
  for (int y = dirty_y0_; y <= dirty_y1_; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * ideal_w_;
    std::fill(zbuffer_.begin() + row + dirty_x0_, zbuffer_.begin() + row + dirty_x1_ + 1, 0.0f);
    std::fill(ideal_triangle_.begin() + row + dirty_x0_, ideal_triangle_.begin() + row + dirty_x1_ + 1, -1);
  }
  dirty_x0_ = ideal_w_;
  dirty_y0_ = ideal_h_;
  dirty_x1_ = dirty_y1_ = -1;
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
    dirty_x0_ = std::min(dirty_x0_, x0);
    dirty_x1_ = std::max(dirty_x1_, x1);
    dirty_y0_ = std::min(dirty_y0_, y0);
    dirty_y1_ = std::max(dirty_y1_, y1);
    const float inv_area = 1.0f / area;
    const float iza = 1.0f / a.z(), izb = 1.0f / b.z(), izc = 1.0f / c.z();
    for (int y = y0; y <= y1; ++y) {
      const float py = static_cast<float>(y);
      float* zrow = zbuffer_.data() + static_cast<std::size_t>(y) * ideal_w_;
      std::int32_t* trow = ideal_triangle_.data() + static_cast<std::size_t>(y) * ideal_w_;
      // The columns of this row inside the triangle: each barycentric is affine in
      // x along a row, so its bound is one division. Widened by a pixel for
      // rounding, the same per-pixel test below decides: a long thin triangle (a
      // cone's side) no longer costs its whole bounding box.
      int xa = x0, xb = x1;
      const auto bound = [&](float slope, float at0, float limit, bool at_least) {
        // slope * x + at0 >= limit (at_least) or <= limit.
        if (slope == 0.f) {
          if (at_least ? !(at0 >= limit - 1e-6f) : !(at0 <= limit + 1e-6f)) xb = xa - 1;
          return;
        }
        const float x = (limit - at0) / slope;
        if (!std::isfinite(x)) return;
        const bool lower = (slope > 0) == at_least;  // x >= bound, else x <= bound
        if (lower) {
          xa = std::max(xa, static_cast<int>(std::floor(std::max(x, -1e6f))) - 1);
        } else {
          xb = std::min(xb, static_cast<int>(std::ceil(std::min(x, 1e6f))) + 1);
        }
      };
      const float k0 = -(qy - by) * inv_area, c0 = edge(bx, by, qx, qy, 0.f, py) * inv_area;
      const float k1 = -(ay - qy) * inv_area, c1 = edge(qx, qy, ax, ay, 0.f, py) * inv_area;
      bound(k0, c0, -1e-4f, true);
      bound(k1, c1, -1e-4f, true);
      bound(k0 + k1, c0 + c1, 1.0f + 1e-4f, false);
      for (int x = xa; x <= xb; ++x) {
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
  // Return last frame's region to background, then find this frame's region.
  for (int y = out.roi_y0; y < out.roi_y1; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * out.width;
    std::fill(out.triangle.begin() + row + out.roi_x0, out.triangle.begin() + row + out.roi_x1, -1);
    std::fill(out.depth.begin() + row + out.roi_x0, out.depth.begin() + row + out.roi_x1,
              std::numeric_limits<float>::infinity());
  }
  int rx0 = out.width, rx1 = 0, ry0 = out.height, ry1 = 0;
  for (int y = 0; y < out.height; ++y) {
    if (row_ideal_max_[y] >= dirty_y0_ && row_ideal_min_[y] <= dirty_y1_) {
      ry0 = std::min(ry0, y);
      ry1 = y + 1;
    }
  }
  for (int x = 0; x < out.width; ++x) {
    if (col_ideal_max_[x] >= dirty_x0_ && col_ideal_min_[x] <= dirty_x1_) {
      rx0 = std::min(rx0, x);
      rx1 = x + 1;
    }
  }
  if (rx0 >= rx1 || ry0 >= ry1) rx0 = rx1 = ry0 = ry1 = 0;
  out.roi_x0 = rx0;
  out.roi_x1 = rx1;
  out.roi_y0 = ry0;
  out.roi_y1 = ry1;
  for (int py = ry0; py < ry1; ++py) {
    for (int px = rx0; px < rx1; ++px) {
      const std::size_t i = static_cast<std::size_t>(py) * out.width + px;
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
  }
  shade_markers(object, pose, out);
}

bool SurfaceRenderer::single_sample(const SceneObject& object, std::span<const std::uint32_t> near,
                                    const Eigen::Vector3f& p, float reach_mm, float& ir, float& vis) const noexcept {
  constexpr double kExtent = markers::MarkerTexture::kExtent;
  for (const std::uint32_t m : near) {
    const markers::MarkerFrame& f = object.marker_frame(m);
    const Eigen::Vector3f rel = p - f.centre;
    const double a = rel.dot(f.tangent) / f.size, b = rel.dot(f.bitangent) / f.size;
    const double h = std::abs(rel.dot(f.normal)), r = reach_mm / f.size;
    if (std::abs(a) >= kExtent + r || std::abs(b) >= kExtent + r || h > 0.25 * f.size + reach_mm) continue;  // missed
    if (std::abs(a) >= kExtent - r || std::abs(b) >= kExtent - r || h > 0.25 * f.size - reach_mm) return false;
    if (shading_.visible && object.visible_texture().flat_reach(a, b) < r) return false;
    if (shading_.infrared && object.ir_texture().flat_reach(a, b) < r) return false;
    if (shading_.infrared) ir = std::min(ir, object.ir_texture().sample(a, b));
    if (shading_.visible) vis = std::min(vis, object.visible_texture().sample(a, b));
  }
  return true;
}

void SurfaceRenderer::shade_markers(const SceneObject& object, const geometry::RigidTransform& pose,
                                    SurfaceBuffer& out) const {
  if (!shading_.infrared && !shading_.visible) return;
  const int w = out.width, h = out.height;
  const Eigen::Matrix3f rt = pose.R.transpose().cast<float>();
  for (int y = out.roi_y0; y < out.roi_y1; ++y) {
    for (int x = out.roi_x0; x < out.roi_x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const std::int32_t ti = out.triangle[i];
      if (ti < 0) continue;
      const auto candidates = object.markers_near(static_cast<std::uint32_t>(ti));
      if (candidates.empty()) continue;
      // Most pixels of a long triangle are far from all of its markers: rule them out
      // before the footprint is measured, with a bound on it. Two neighbouring rays
      // ray_step_ apart meet the tangent plane at most d ray_step_ / cos(incidence)
      // away each (first order; the neighbour's incidence differs by ray_step_, which
      // the 25 % margin covers while cos >= 0.2; at grazing incidence no bound).
      if (const float cos_i = out.cos_incidence[i]; cos_i >= 0.2f) {
        const float bound = 2.5f * out.distance[i] * ray_step_ / cos_i;
        bool any = false;
        for (const std::uint32_t m : candidates) {
          const markers::MarkerFrame& mk = object.marker_frame(m);
          const float reach = mk.reach + bound;
          if ((out.point_model[i] - mk.centre).squaredNorm() <= reach * reach) {
            any = true;
            break;
          }
        }
        if (!any) continue;
      }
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
      // Only markers whose texture square can reach this pixel's footprint are
      // supersampled (long triangles list many markers; a pixel touches at most a few).
      std::uint32_t near_buf[8];
      std::size_t near_count = 0;
      const float footprint = jx.norm() + jy.norm();
      for (const std::uint32_t m : candidates) {
        const markers::MarkerFrame& mk = object.marker_frame(m);
        const float reach = mk.reach + footprint;
        if ((out.point_model[i] - mk.centre).squaredNorm() <= reach * reach && near_count < 8) {
          near_buf[near_count++] = m;
        }
      }
      if (near_count == 0) continue;
      const std::span<const std::uint32_t> near(near_buf, near_count);
      // One sample where the footprint fits: every supersample lies within half the
      // footprint of the pixel's point (a, b are along unit vectors of the tangent
      // plane, so no farther in texture units), and where each marker is either
      // clearly missed or flat over that reach, every supersample reads what the
      // centre reads (within 2 MarkerTexture::kFlatTolerance).
      if (float ir_c = 1.f, vis_c = 1.f;
          single_sample(object, near, out.point_model[i], 0.5f * footprint, ir_c, vis_c)) {
        out.albedo_ir[i] = ir_c;
        out.albedo_visible[i] = vis_c;
        continue;
      }
      float ir = 0, vis = 0;
      const int sub = shading_.supersample;
      const auto fsub = static_cast<float>(sub);
      for (int sy_i = 0; sy_i < sub; ++sy_i) {
        for (int sx_i = 0; sx_i < sub; ++sx_i) {
          const float ox = (static_cast<float>(sx_i) + 0.5f) / fsub - 0.5f;
          const float oy = (static_cast<float>(sy_i) + 0.5f) / fsub - 0.5f;
          const Eigen::Vector3f p = out.point_model[i] + ox * jx + oy * jy;
          float ir_s = 1.0f, vis_s = 1.0f;
          for (const std::uint32_t m : near) {
            double a = 0, b = 0;
            if (!markers::marker_coordinates(object.marker_frame(m), p, a, b)) continue;
            if (shading_.infrared) ir_s = std::min(ir_s, object.ir_texture().sample(a, b));
            if (shading_.visible) vis_s = std::min(vis_s, object.visible_texture().sample(a, b));
          }
          ir += ir_s;
          vis += vis_s;
        }
      }
      out.albedo_ir[i] = ir / (fsub * fsub);
      out.albedo_visible[i] = vis / (fsub * fsub);
    }
  }
}

}  // namespace fabmark::render
