// SPDX-License-Identifier: MIT
#include "app/sim/occluder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fabmark::sim {

std::optional<float> Capsule::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& d) const noexcept {
  // The cylinder around the axis first (a quadratic in t, the hit kept only between
  // the end planes), then the sphere at the nearer end.
  const Eigen::Vector3f ba = b - a, oa = origin - a;
  const float baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const float qa = baba - bard * bard;
  const float qb = baba * rdoa - baoa * bard;
  const float qc = baba * oaoa - baoa * baoa - radius * radius * baba;
  const float h = qb * qb - qa * qc;
  if (h < 0) return std::nullopt;
  if (qa > 1e-9f * baba) {
    const float t = (-qb - std::sqrt(h)) / qa;
    const float y = baoa + t * bard;
    if (y > 0 && y < baba) return t > 0 ? std::optional<float>(t) : std::nullopt;
    // Past an end plane: that end's sphere.
    const Eigen::Vector3f oc = y <= 0 ? oa : Eigen::Vector3f(origin - b);
    const float sb = d.dot(oc), sc = oc.dot(oc) - radius * radius, sh = sb * sb - sc;
    if (sh <= 0) return std::nullopt;
    const float ts = -sb - std::sqrt(sh);
    return ts > 0 ? std::optional<float>(ts) : std::nullopt;
  }
  // A ray along the axis meets an end's sphere.
  float best = -1;
  for (const Eigen::Vector3f& c : {a, b}) {
    const Eigen::Vector3f oc = origin - c;
    const float sb = d.dot(oc), sh = sb * sb - (oc.dot(oc) - radius * radius);
    if (sh <= 0) continue;
    const float ts = -sb - std::sqrt(sh);
    if (ts > 0 && (best < 0 || ts < best)) best = ts;
  }
  return best > 0 ? std::optional<float>(best) : std::nullopt;
}

Eigen::Vector3f Capsule::normal_at(const Eigen::Vector3f& p) const noexcept {
  const Eigen::Vector3f ba = b - a;
  const float baba = ba.dot(ba);
  const float s = baba > 0 ? std::clamp((p - a).dot(ba) / baba, 0.f, 1.f) : 0.f;
  const Eigen::Vector3f n = p - (a + s * ba);
  const float len = n.norm();
  return len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(-Eigen::Vector3f::UnitZ());
}

Capsule Occluder::at(double t_s, const geometry::RigidTransform& camera_from_left) const noexcept {
  const Eigen::Vector3d offset = period_s > 0
                                     ? Eigen::Vector3d(sweep_mm * std::sin(2 * std::numbers::pi * t_s / period_s))
                                     : Eigen::Vector3d::Zero();
  Capsule c;
  c.a = camera_from_left.apply(from_left + offset).cast<float>();
  c.b = camera_from_left.apply(to_left + offset).cast<float>();
  c.radius = static_cast<float>(radius_mm);
  return c;
}

Occluder sweeping_forearm(const geometry::TriangleMesh& mesh, const geometry::RigidTransform& pose, double radius_mm,
                          double gap_mm) {
  const Eigen::Vector3d centre = pose.apply(mesh.bounds().centre().cast<double>());
  const double half_width = 0.5 * mesh.bounds().size().cast<double>().norm() + radius_mm;
  Occluder hand;
  hand.from_left = Eigen::Vector3d(centre.x(), centre.y() - 400, centre.z() - gap_mm);
  hand.to_left = Eigen::Vector3d(centre.x(), centre.y() + 0.3 * half_width, centre.z() - gap_mm);
  hand.radius_mm = radius_mm;
  hand.sweep_mm = Eigen::Vector3d(1.2 * half_width, 0, 0);
  hand.period_s = 4;
  return hand;
}

int draw_occluder(const Capsule& capsule, const Occluder& occluder, const render::SurfaceRenderer& renderer,
                  render::SurfaceBuffer& view) {
  const geometry::PinholeCamera& camera = renderer.camera();
  const int w = view.width, h = view.height;
  // The pixels the capsule can cover: its bounding box's corners projected, with a
  // margin for the lens's distortion; the whole image when a corner is behind the lens.
  int x0 = 0, y0 = 0, x1 = w, y1 = h;
  const Eigen::Vector3f lo = capsule.a.cwiseMin(capsule.b) - Eigen::Vector3f::Constant(capsule.radius);
  const Eigen::Vector3f hi = capsule.a.cwiseMax(capsule.b) + Eigen::Vector3f::Constant(capsule.radius);
  bool bounded = true;
  double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
  for (int k = 0; k < 8 && bounded; ++k) {
    const Eigen::Vector3d corner((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    const auto px = corner.z() > 1.0 ? camera.project(corner) : std::nullopt;
    if (!px) {
      bounded = false;
      break;
    }
    u0 = std::min(u0, px->x());
    u1 = std::max(u1, px->x());
    v0 = std::min(v0, px->y());
    v1 = std::max(v1, px->y());
  }
  if (bounded) {
    constexpr double kMargin = 8;
    x0 = static_cast<int>(std::clamp(std::floor(u0 - kMargin), 0.0, static_cast<double>(w)));
    x1 = static_cast<int>(std::clamp(std::ceil(u1 + kMargin), 0.0, static_cast<double>(w)));
    y0 = static_cast<int>(std::clamp(std::floor(v0 - kMargin), 0.0, static_cast<double>(h)));
    y1 = static_cast<int>(std::clamp(std::ceil(v1 + kMargin), 0.0, static_cast<double>(h)));
  }
  const float visible = occluder.albedo_rgb.mean();
  int drawn = 0, dx0 = w, dy0 = h, dx1 = 0, dy1 = 0;
  const Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const Eigen::Vector3f& ray = renderer.ray(i);
      const auto t = capsule.intersect(centre, ray);
      if (!t || (view.seen(i) && !(*t < view.distance[i]))) continue;
      const Eigen::Vector3f p = *t * ray;
      const Eigen::Vector3f n = capsule.normal_at(p);
      view.triangle[i] = render::kOccluderTriangle;
      view.distance[i] = *t;
      view.depth[i] = p.z();
      view.point_model[i] = p;
      view.normal_cam[i] = n;
      view.cos_incidence[i] = std::max(0.f, -n.dot(ray));
      view.albedo_ir[i] = occluder.albedo_ir;
      view.albedo_visible[i] = visible;
      ++drawn;
      dx0 = std::min(dx0, x);
      dx1 = std::max(dx1, x + 1);
      dy0 = std::min(dy0, y);
      dy1 = std::max(dy1, y + 1);
    }
  }
  if (drawn > 0) {
    const bool had = view.roi_x1 > view.roi_x0 && view.roi_y1 > view.roi_y0;
    view.roi_x0 = had ? std::min(view.roi_x0, dx0) : dx0;
    view.roi_y0 = had ? std::min(view.roi_y0, dy0) : dy0;
    view.roi_x1 = had ? std::max(view.roi_x1, dx1) : dx1;
    view.roi_y1 = had ? std::max(view.roi_y1, dy1) : dy1;
  }
  return drawn;
}

}  // namespace fabmark::sim
