// SPDX-License-Identifier: MIT
#include "app/fabrication/texture_atlas.hpp"

#include <unordered_map>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fabmark::fabrication {
namespace {

// A triangle steeper than MarkerPaint's facing limit to the marker plane gets no ink
// from it and would take a sliver of its chart.
constexpr float kMinFacing = MarkerPaint::kMinFacing;
constexpr int kBackgroundPatch = 4;  // texels: the uniform background needs no more

struct ChartBuild {
  int marker = -1;
  std::vector<std::uint32_t> triangles;
  std::vector<std::uint32_t> neighbours;  // markers whose paint can reach this chart
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e30), hi = Eigen::Vector2d::Constant(-1e30);
  int w = kBackgroundPatch, h = kBackgroundPatch;
  int slot_x = 0, slot_y = 0;
};

Eigen::Vector2d plane_coords(const markers::MarkerPlacement& m, const Eigen::Vector3f& p) {
  const Eigen::Vector3d rel = p.cast<double>() - m.centre;
  return {rel.dot(m.tangent), rel.dot(m.bitangent())};
}

// Distance from p to triangle abc: to the plane when p projects inside, else to
// the nearest edge.
float triangle_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                        const Eigen::Vector3f& p) {
  const Eigen::Vector3f n = (b - a).cross(c - a);
  const float n2 = n.squaredNorm();
  if (n2 > 0) {
    const Eigen::Vector3f q = p - n * ((p - a).dot(n) / n2);
    const bool inside =
        (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 && (a - c).cross(q - c).dot(n) >= 0;
    if (inside) return (p - q).norm();
  }
  auto segment = [&p](const Eigen::Vector3f& u, const Eigen::Vector3f& v) {
    const Eigen::Vector3f uv = v - u;
    const float len2 = uv.squaredNorm();
    const float t = len2 > 0 ? std::clamp((p - u).dot(uv) / len2, 0.0f, 1.0f) : 0.0f;
    return (u + t * uv - p).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

// Which marker's chart a triangle belongs to: the one whose reach it enters most.
std::vector<int> assign_triangles(const geometry::TriangleMesh& mesh, const MarkerPaint& paint) {
  const auto& markers = paint.layout().markers;
  std::vector<int> owner(mesh.triangles.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3f centroid = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0f;
    float radius = 0;
    for (const auto v : tri) radius = std::max(radius, (mesh.vertices[v] - centroid).norm());
    const Eigen::Vector3f n = mesh.face_normal(t);
    double best = 0;
    for (std::size_t m = 0; m < markers.size(); ++m) {
      const auto& mk = markers[m];
      const Eigen::Vector3f rel = centroid - mk.centre.cast<float>();
      if (rel.norm() - radius > paint.reach_mm(m)) continue;  // cheap bound first
      const double over = triangle_distance(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]],
                                            mk.centre.cast<float>()) -
                          paint.reach_mm(m);
      if (over > 0) continue;
      if (n.dot(mk.normal.cast<float>()) < kMinFacing) continue;
      if (std::abs(rel.dot(mk.normal.cast<float>())) > 0.25f * static_cast<float>(mk.size) + radius) continue;
      if (owner[t] < 0 || over < best) {
        owner[t] = static_cast<int>(m);
        best = over;
      }
    }
  }
  return owner;
}

// Shelf packing, tallest first; returns the atlas size.
cv::Size pack(std::vector<ChartBuild>& charts, int gutter) {
  std::vector<std::size_t> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return charts[a].h > charts[b].h; });
  double area = 0;
  int widest = 0;
  for (const auto& c : charts) {
    area += static_cast<double>(c.w + 2 * gutter) * (c.h + 2 * gutter);
    widest = std::max(widest, c.w + 2 * gutter);
  }
  const int width = std::max(widest, static_cast<int>(std::ceil(std::sqrt(area) * 1.1)));
  int x = 0, y = 0, shelf = 0;
  for (const std::size_t i : order) {
    auto& c = charts[i];
    const int sw = c.w + 2 * gutter, sh = c.h + 2 * gutter;
    if (x + sw > width) {
      x = 0;
      y += shelf;
      shelf = 0;
    }
    c.slot_x = x;
    c.slot_y = y;
    x += sw;
    shelf = std::max(shelf, sh);
  }
  // Sides a multiple of the gutter (a power of two): whole texels at every mip level kept.
  auto round_up = [gutter](int v) { return (v + gutter - 1) / gutter * gutter; };
  return {round_up(width), round_up(y + shelf)};
}

void bake_triangle(const geometry::TriangleMesh& mesh, std::uint32_t t, const std::array<Eigen::Vector2d, 3>& xy,
                   const markers::MarkerPlacement& owner, float texel_mm, const MarkerPaint& paint,
                   std::span<const std::uint32_t> neighbours, cv::Mat& darkness, cv::Mat& baked) {
  const Eigen::Vector3f tangent = owner.tangent.cast<float>(), bitangent = owner.bitangent().cast<float>();
  const auto& tri = mesh.triangles[t];
  const double area = (xy[1] - xy[0]).x() * (xy[2] - xy[0]).y() - (xy[1] - xy[0]).y() * (xy[2] - xy[0]).x();
  if (std::abs(area) < 1e-12) return;  // edge-on to the plane: its neighbours' texels cover it
  auto barycentric = [&](double px, double py) {
    const Eigen::Vector2d p(px, py);
    auto edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    };
    return Eigen::Vector3d(edge(xy[1], xy[2]) / area, edge(xy[2], xy[0]) / area, edge(xy[0], xy[1]) / area);
  };
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({xy[0].x(), xy[1].x(), xy[2].x()}))));
  const int x1 = std::min(darkness.cols - 1, static_cast<int>(std::ceil(std::max({xy[0].x(), xy[1].x(), xy[2].x()}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({xy[0].y(), xy[1].y(), xy[2].y()}))));
  const int y1 = std::min(darkness.rows - 1, static_cast<int>(std::ceil(std::max({xy[0].y(), xy[1].y(), xy[2].y()}))));
  const Eigen::Vector3f& a = mesh.vertices[tri[0]];
  const Eigen::Vector3f& b = mesh.vertices[tri[1]];
  const Eigen::Vector3f& c = mesh.vertices[tri[2]];
  const Eigen::Vector3f n = mesh.face_normal(t);
  for (int y = y0; y <= y1; ++y) {
    auto* row = darkness.ptr<float>(y);
    auto* done = baked.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector3d l = barycentric(x + 0.5, y + 0.5);
      if (l.minCoeff() < -1e-9) continue;
      // The texel's own surface point, then 2 x 2 samples around it offset in the
      // chart's plane (a quarter texel each way): the owner marker sees exactly
      // the texel's footprint, and nothing is extrapolated past a sliver's edge.
      const Eigen::Vector3f p0 =
          static_cast<float>(l.x()) * a + static_cast<float>(l.y()) * b + static_cast<float>(l.z()) * c;
      float sum = 0;
      for (int s = 0; s < 4; ++s) {
        const float du = (s & 1 ? 0.25f : -0.25f) * texel_mm, dv = (s & 2 ? 0.25f : -0.25f) * texel_mm;
        // Image rows run against the bitangent (see bake_atlas).
        sum += paint.darkness_at(p0 + du * tangent - dv * bitangent, n, neighbours);
      }
      row[x] = sum / 4;
      done[x] = 1;
    }
  }
}

// Texels of a chart's slot that no triangle covers (the chart's ragged border and
// its gutter) take the marker's appearance on its tangent plane, which is what the
// print continues into beyond the chart: mip levels mixing them see the marker's
// own surroundings (background, here), never another chart, and no dark ring
// texel is smeared outwards as edge dilation would.
void pad_slot(const markers::MarkerPlacement& mk, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
              const cv::Rect& chart, const cv::Rect& slot, double ppm, const MarkerPaint& paint,
              std::span<const std::uint32_t> neighbours, cv::Mat& darkness, const cv::Mat& baked) {
  const Eigen::Vector3f n = mk.normal.cast<float>();
  for (int y = slot.y; y < slot.y + slot.height; ++y) {
    for (int x = slot.x; x < slot.x + slot.width; ++x) {
      if (baked.at<std::uint8_t>(y, x) != 0) continue;
      // Inverse of the chart map in bake_atlas.
      const double a = lo.x() + (x - chart.x) / ppm, b = hi.y() - (y - chart.y) / ppm;
      const Eigen::Vector3f p = (mk.centre + a * mk.tangent + b * mk.bitangent()).cast<float>();
      darkness.at<float>(y, x) = paint.darkness_at(p, n, neighbours);
    }
  }
}

}  // namespace

Result<TexturedMesh> bake_atlas(geometry::TriangleMesh mesh, const MarkerPaint& paint, const ExportOptions& options) {
  const auto& markers = paint.layout().markers;
  const double ppm = 1.0 / options.texel_mm();
  const int gutter = std::max(1, options.gutter_texels);
  const std::vector<int> owner = assign_triangles(mesh, paint);

  // Chart 0 is the background patch; chart 1 + m belongs to marker m.
  std::vector<ChartBuild> charts(markers.size() + 1);
  for (std::size_t m = 0; m < markers.size(); ++m) charts[m + 1].marker = static_cast<int>(m);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    auto& chart = charts[static_cast<std::size_t>(owner[t] + 1)];
    chart.triangles.push_back(static_cast<std::uint32_t>(t));
    if (owner[t] < 0) continue;
    for (const auto v : mesh.triangles[t]) {
      const Eigen::Vector2d ab = plane_coords(markers[static_cast<std::size_t>(owner[t])], mesh.vertices[v]);
      chart.lo = chart.lo.cwiseMin(ab);
      chart.hi = chart.hi.cwiseMax(ab);
    }
  }
  for (std::size_t m = 0; m < markers.size(); ++m) {
    auto& chart = charts[m + 1];
    if (chart.triangles.empty()) {
      return Status::error(ErrorCode::internal, "marker %zu: no triangle of the mesh lies under it", m);
    }
    chart.w = static_cast<int>(std::ceil((chart.hi.x() - chart.lo.x()) * ppm)) + 1;
    chart.h = static_cast<int>(std::ceil((chart.hi.y() - chart.lo.y()) * ppm)) + 1;
    // Farthest a chart point can be from the marker centre: the box in the plane and
    // the printed side's depth (markers/printed_marker.hpp).
    const double radius =
        0.5 * (chart.hi - chart.lo).norm() + (0.5 * (chart.hi + chart.lo)).norm() + 0.25 * markers[m].size;
    for (std::size_t k = 0; k < markers.size(); ++k) {
      if ((markers[k].centre - markers[m].centre).norm() <= radius + std::sqrt(2.0) * paint.reach_mm(k) + 1.0)
        chart.neighbours.push_back(static_cast<std::uint32_t>(k));
    }
  }
  const cv::Size size = pack(charts, gutter);
  if (size.width > kMaxAtlasSide || size.height > kMaxAtlasSide) {
    return Status::error(ErrorCode::out_of_range,
                         "the atlas at %.0f dpi would be %d x %d texels; expected at most %d a side (lower --dpi)",
                         options.dpi, size.width, size.height, kMaxAtlasSide);
  }

  TexturedMesh out;
  out.texels_per_mm = ppm;
  out.darkness = cv::Mat::zeros(size, CV_32F);
  cv::Mat baked = cv::Mat::zeros(size, CV_8U);
  out.triangle_chart.assign(mesh.triangles.size(), 0);
  mesh.corner_uvs.assign(mesh.triangles.size(), {});
  auto to_uv = [&](const Eigen::Vector2d& xy) {
    return Eigen::Vector2f(static_cast<float>(xy.x() / size.width), static_cast<float>(1.0 - xy.y() / size.height));
  };
  for (std::size_t ci = 0; ci < charts.size(); ++ci) {
    const auto& chart = charts[ci];
    const cv::Rect rect(chart.slot_x + gutter, chart.slot_y + gutter, chart.w, chart.h);
    out.charts.push_back({chart.marker, rect});
    if (chart.marker < 0) {
      baked(rect).setTo(1);  // darkness 0 already
      const std::array<Eigen::Vector2d, 3> xy = {Eigen::Vector2d(rect.x + 1.0, rect.y + 1.0),
                                                 Eigen::Vector2d(rect.x + 3.0, rect.y + 1.0),
                                                 Eigen::Vector2d(rect.x + 1.0, rect.y + 3.0)};
      for (const auto t : chart.triangles) {
        out.triangle_chart[t] = static_cast<int>(ci);
        mesh.corner_uvs[t] = {to_uv(xy[0]), to_uv(xy[1]), to_uv(xy[2])};
      }
      continue;
    }
    const auto& mk = markers[static_cast<std::size_t>(chart.marker)];
    for (const auto t : chart.triangles) {
      std::array<Eigen::Vector2d, 3> xy;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d ab = plane_coords(mk, mesh.vertices[mesh.triangles[t][k]]);
        // Image rows run down, the bitangent up: the chart reads as seen from outside.
        xy[k] = {rect.x + 0.5 + (ab.x() - chart.lo.x()) * ppm, rect.y + 0.5 + (chart.hi.y() - ab.y()) * ppm};
      }
      out.triangle_chart[t] = static_cast<int>(ci);
      mesh.corner_uvs[t] = {to_uv(xy[0]), to_uv(xy[1]), to_uv(xy[2])};
      bake_triangle(mesh, t, xy, mk, static_cast<float>(1.0 / ppm), paint, chart.neighbours, out.darkness, baked);
    }
  }
  for (std::size_t ci = 0; ci < charts.size(); ++ci) {
    const auto& chart = charts[ci];
    if (chart.marker < 0) continue;  // the background patch and its gutter are background already
    const cv::Rect& rect = out.charts[ci].texels;
    const cv::Rect slot(rect.x - gutter, rect.y - gutter, rect.width + 2 * gutter, rect.height + 2 * gutter);
    pad_slot(markers[static_cast<std::size_t>(chart.marker)], chart.lo, chart.hi, rect,
             slot & cv::Rect(0, 0, size.width, size.height), ppm, paint, chart.neighbours, out.darkness, baked);
  }
  out.mesh = std::move(mesh);
  return out;
}

TextureCorners texture_corners(const TexturedMesh& textured) {
  const auto& mesh = textured.mesh;
  TextureCorners out;
  out.face_uv.resize(mesh.triangles.size());
  std::unordered_map<std::uint64_t, std::uint32_t> corner_index;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = (static_cast<std::uint64_t>(mesh.triangles[t][k]) << 20) |
                                static_cast<std::uint64_t>(textured.triangle_chart[t]);
      const auto [it, fresh] = corner_index.emplace(key, static_cast<std::uint32_t>(out.uvs.size()));
      if (fresh) out.uvs.push_back(mesh.corner_uvs[t][k]);
      out.face_uv[t][k] = it->second;
    }
  }
  return out;
}

cv::Mat atlas_colours(const cv::Mat& darkness, const ExportOptions& options) {
  cv::Mat out(darkness.size(), CV_8UC3);
  for (int y = 0; y < darkness.rows; ++y) {
    const auto* d = darkness.ptr<float>(y);
    auto* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < darkness.cols; ++x) {
      const Rgb c = mix_colour(options.background_rgb, options.marker_rgb, d[x]);
      o[x] = cv::Vec3b(c[2], c[1], c[0]);
    }
  }
  return out;
}

}  // namespace fabmark::fabrication
