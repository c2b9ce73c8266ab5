// SPDX-License-Identifier: MIT
#include "app/sim/board_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fabmark::sim {
namespace {

// A plane in one camera's frame: the face's outward normal and the frame's
// origin and axes, so a ray's hit gives plane coordinates.
struct CameraPlane {
  Eigen::Vector3f origin, u_axis, v_axis, normal;  // normal: the plane frame's +z
  bool valid = false;

  static CameraPlane from(const std::optional<geometry::RigidTransform>& to_left,
                          const geometry::RigidTransform& camera_from_left) {
    CameraPlane p;
    if (!to_left) return p;
    const geometry::RigidTransform to_cam = camera_from_left * *to_left;
    p.origin = to_cam.t.cast<float>();
    p.u_axis = to_cam.R.col(0).cast<float>();
    p.v_axis = to_cam.R.col(1).cast<float>();
    p.normal = to_cam.R.col(2).cast<float>();
    p.valid = true;
    return p;
  }
  // Distance along the unit ray to the plane (infinity when parallel or behind).
  [[nodiscard]] float hit(const Eigen::Vector3f& ray) const noexcept {
    const float den = normal.dot(ray);
    if (!valid || std::abs(den) < 1e-6f) return std::numeric_limits<float>::infinity();
    const float s = normal.dot(origin) / den;
    return s > 0 ? s : std::numeric_limits<float>::infinity();
  }
  [[nodiscard]] Eigen::Vector2f coordinates(const Eigen::Vector3f& x) const noexcept {
    const Eigen::Vector3f d = x - origin;
    return {u_axis.dot(d), v_axis.dot(d)};
  }
};

struct BoardPrint {
  const ChessboardTarget& board;
  float s, u0, v0, u1, v1;  // squares cover [u0, u1) x [v0, v1)
  explicit BoardPrint(const ChessboardTarget& b)
      : board(b),
        s(static_cast<float>(b.square_mm)),
        u0(-s),
        v0(-s),
        u1(static_cast<float>(b.columns) * s),
        v1(static_cast<float>(b.rows) * s) {}
  [[nodiscard]] bool on_paper(const Eigen::Vector2f& uv) const noexcept {
    const auto m = static_cast<float>(board.margin_mm);
    return uv.x() >= u0 - m && uv.x() <= u1 + m && uv.y() >= v0 - m && uv.y() <= v1 + m;
  }
  [[nodiscard]] bool toner(const Eigen::Vector2f& uv) const noexcept {
    if (uv.x() < u0 || uv.x() >= u1 || uv.y() < v0 || uv.y() >= v1) return false;
    const auto a = static_cast<int>(std::floor(uv.x() / s)), b = static_cast<int>(std::floor(uv.y() / s));
    return ((a + b) & 1) == 0;  // the corner squares are black, as printed boards usually are
  }
  // Distance to the nearest edge between toner and paper, board mm.
  [[nodiscard]] float edge_distance(const Eigen::Vector2f& uv) const noexcept {
    const auto line = [this](float x) { return std::abs(x - s * std::round(x / s)); };
    return std::min(line(uv.x()), line(uv.y()));
  }
};

}  // namespace

void render_board_scene(const ChessboardTarget& board, const BoardScene& scene, const render::SurfaceRenderer& rays,
                        const geometry::RigidTransform& camera_from_left, render::SurfaceBuffer& out) {
  const geometry::PinholeCamera& cam = rays.camera();
  if (out.width != cam.width || out.height != cam.height) out.resize(cam.width, cam.height);
  const int w = cam.width, h = cam.height;
  const CameraPlane plate = CameraPlane::from(scene.board_to_left, camera_from_left);
  const CameraPlane wall = CameraPlane::from(scene.wall_to_left, camera_from_left);
  const BoardPrint print(board);
  int x0 = w, y0 = h, x1 = 0, y1 = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const Eigen::Vector3f& r = rays.ray(i);
      float s = plate.hit(r);
      bool on_board = false;
      Eigen::Vector2f uv(0, 0);
      if (std::isfinite(s)) {
        uv = plate.coordinates(s * r);
        on_board = print.on_paper(uv);
      }
      const CameraPlane* plane = &plate;
      if (!on_board) {
        s = wall.hit(r);
        if (!std::isfinite(s)) {
          out.triangle[i] = -1;
          out.depth[i] = std::numeric_limits<float>::infinity();
          continue;
        }
        plane = &wall;
        uv = wall.coordinates(s * r);
      }
      Eigen::Vector3f n = plane->normal;
      if (n.dot(r) > 0) n = -n;  // the face towards this camera
      out.triangle[i] = on_board ? 0 : 1;
      out.distance[i] = s;
      out.depth[i] = s * r.z();
      out.point_model[i] = Eigen::Vector3f(uv.x(), uv.y(), 0);
      out.normal_cam[i] = n;
      out.cos_incidence[i] = -n.dot(r);
      // The printed face looks along -z: from behind, the camera sees blank paper.
      const bool front = plane->normal.dot(r) > 0;
      float toner = 0;
      // A pixel's footprint is about distance / f across, stretched by 1 / cos at
      // grazing angles: farther than twice that from every edge, it sees one colour.
      const float footprint = s / static_cast<float>(std::min(cam.fx, cam.fy)) / std::max(-n.dot(r), 0.2f);
      if (on_board && front && print.edge_distance(uv) > 2.f * footprint) {
        toner = print.toner(uv) ? 1.f : 0.f;
      } else if (on_board && front) {
        // The pixel's footprint on the board from its right and lower neighbours'
        // rays (the left and upper ones at the image's last column and row).
        const std::size_t ix = x + 1 < w ? i + 1 : i - 1;
        const std::size_t iy = y + 1 < h ? i + static_cast<std::size_t>(w) : i - static_cast<std::size_t>(w);
        const float sx = plate.hit(rays.ray(ix)), sy = plate.hit(rays.ray(iy));
        Eigen::Vector2f jx(0, 0), jy(0, 0);
        if (std::isfinite(sx)) jx = (plate.coordinates(sx * rays.ray(ix)) - uv) * (x + 1 < w ? 1.f : -1.f);
        if (std::isfinite(sy)) jy = (plate.coordinates(sy * rays.ray(iy)) - uv) * (y + 1 < h ? 1.f : -1.f);
        const float reach = 0.75f * (jx.norm() + jy.norm());
        if (print.edge_distance(uv) > reach) {
          toner = print.toner(uv) ? 1.f : 0.f;
        } else {
          int hits = 0;
          for (int a = 0; a < 4; ++a) {
            for (int b = 0; b < 4; ++b) {
              const float ox = (static_cast<float>(a) + 0.5f) / 4.f - 0.5f;
              const float oy = (static_cast<float>(b) + 0.5f) / 4.f - 0.5f;
              hits += print.toner(uv + ox * jx + oy * jy) ? 1 : 0;
            }
          }
          toner = static_cast<float>(hits) / 16.f;
        }
      }
      if (on_board) {
        out.albedo_visible[i] = board.white_visible + toner * (board.black_visible - board.white_visible);
        out.albedo_ir[i] = board.white_ir + toner * (board.black_ir - board.white_ir);
      } else {
        out.albedo_visible[i] = out.albedo_ir[i] = scene.wall_albedo;
      }
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x + 1);
      y1 = std::max(y1, y + 1);
    }
  }
  if (x1 <= x0) x0 = y0 = x1 = y1 = 0;
  out.roi_x0 = x0;
  out.roi_y0 = y0;
  out.roi_x1 = x1;
  out.roi_y1 = y1;
}

}  // namespace fabmark::sim
