// SPDX-License-Identifier: MIT
#include "app/geometry/primitives.hpp"

#include <cmath>
#include <numbers>

namespace fabmark::geometry {
namespace {

int round_up4(int n) { return std::max(4, (n + 3) / 4 * 4); }

Eigen::Vector3f on_circle(double r, int k, int n, double z) {
  const double a = 2 * std::numbers::pi * k / n;
  // Exact values at quarter turns keep the bounding box exact in float.
  double c = std::cos(a), s = std::sin(a);
  if (k * 4 % n == 0) {
    const int q = k * 4 / n;
    c = q == 0 ? 1 : q == 2 ? -1 : 0;
    s = q == 1 ? 1 : q == 3 ? -1 : 0;
  }
  return {static_cast<float>(r * c), static_cast<float>(r * s), static_cast<float>(z)};
}

// Adds a disk fan around a centre vertex; `up` selects the winding so its normal is +z or -z.
void add_disk(TriangleMesh& m, std::uint32_t centre, std::uint32_t ring_start, int n, bool up) {
  for (int k = 0; k < n; ++k) {
    const auto a = ring_start + static_cast<std::uint32_t>(k);
    const auto b = ring_start + static_cast<std::uint32_t>((k + 1) % n);
    m.triangles.push_back(up ? Triangle{centre, a, b} : Triangle{centre, b, a});
  }
}

}  // namespace

TriangleMesh make_cone(double radius, double height, int segments) {
  const int n = round_up4(segments);
  TriangleMesh m;
  for (int k = 0; k < n; ++k) m.vertices.push_back(on_circle(radius, k, n, 0));
  const auto apex = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(height));
  const auto base = apex + 1;
  m.vertices.emplace_back(0.f, 0.f, 0.f);
  const auto u_of = [n](int k) { return static_cast<float>(k) / static_cast<float>(n); };
  for (int k = 0; k < n; ++k) {
    m.triangles.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>((k + 1) % n), apex});
    // The last triangle ends at u = 1, not at vertex 0's u = 0: the seam. The apex
    // takes each triangle's middle angle (it has every angle).
    m.corner_uvs.push_back({Eigen::Vector2f(u_of(k), 0.f), Eigen::Vector2f(u_of(k + 1), 0.f),
                            Eigen::Vector2f(u_of(k) + 0.5f / static_cast<float>(n), 1.f)});
  }
  add_disk(m, base, 0, n, false);
  const auto disc = [&](std::uint32_t v) {
    const Eigen::Vector3f& p = m.vertices[v];
    const float r = static_cast<float>(radius);
    return Eigen::Vector2f(0.5f - 0.5f * p.x() / r, 0.5f + 0.5f * p.y() / r);
  };
  for (std::size_t t = static_cast<std::size_t>(n); t < m.triangles.size(); ++t) {
    const Triangle& tri = m.triangles[t];
    m.corner_uvs.push_back({disc(tri[0]), disc(tri[1]), disc(tri[2])});
  }
  m.compute_vertex_normals();
  return m;
}

TriangleMesh make_ball(double radius, int segments, int rings) {
  const int n = round_up4(segments);
  const int r = std::max(2, (rings + 1) / 2 * 2);  // even: an equator ring exists
  TriangleMesh m;
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(radius));  // north pole
  for (int i = 1; i < r; ++i) {
    const double theta = std::numbers::pi * i / r;
    const double z = (2 * i == r) ? 0.0 : radius * std::cos(theta);
    const double rho = (2 * i == r) ? radius : radius * std::sin(theta);
    for (int k = 0; k < n; ++k) m.vertices.push_back(on_circle(rho, k, n, z));
  }
  const auto south = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(-radius));
  auto ring = [n](int i, int k) { return static_cast<std::uint32_t>(1 + (i - 1) * n + (k % n)); };
  for (int k = 0; k < n; ++k) m.triangles.push_back({0, ring(1, k), ring(1, k + 1)});
  for (int i = 1; i + 1 < r; ++i) {
    for (int k = 0; k < n; ++k) {
      m.triangles.push_back({ring(i, k), ring(i + 1, k), ring(i + 1, k + 1)});
      m.triangles.push_back({ring(i, k), ring(i + 1, k + 1), ring(i, k + 1)});
    }
  }
  for (int k = 0; k < n; ++k) m.triangles.push_back({south, ring(r - 1, k + 1), ring(r - 1, k)});
  m.normals.resize(m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) m.normals[i] = m.vertices[i].normalized();
  return m;
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
  const int n = round_up4(segments);
  TriangleMesh m;
  for (int k = 0; k < n; ++k) m.vertices.push_back(on_circle(radius, k, n, 0));
  for (int k = 0; k < n; ++k) m.vertices.push_back(on_circle(radius, k, n, height));
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0.f, 0.f, 0.f);
  const auto top = bottom + 1;
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(height));
  const auto un = static_cast<std::uint32_t>(n);
  for (std::uint32_t k = 0; k < un; ++k) {
    const std::uint32_t k1 = (k + 1) % un;
    m.triangles.push_back({k, k1, un + k1});
    m.triangles.push_back({k, un + k1, un + k});
  }
  add_disk(m, bottom, 0, n, false);
  add_disk(m, top, un, n, true);
  m.compute_vertex_normals();
  return m;
}

TriangleMesh make_cube(double size) {
  const auto h = static_cast<float>(size / 2);
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  // Two triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  m.compute_vertex_normals();
  return m;
}

TriangleMesh make_plate(double width, double height, double thickness) {
  TriangleMesh m = make_cube(1.0);
  for (auto& v : m.vertices) {
    v = Eigen::Vector3f(static_cast<float>(v.x() * width), static_cast<float>(v.y() * height),
                        static_cast<float>((v.z() - 0.5) * thickness));
  }
  m.compute_vertex_normals();
  return m;
}

}  // namespace fabmark::geometry
