// SPDX-License-Identifier: MIT
#include "app/markers/flatness.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fabmark::markers {

FlatnessTest::FlatnessTest(const geometry::TriangleMesh& mesh, std::size_t samples, std::uint64_t seed,
                           double max_size_mm)
    : samples_(geometry::sample_surface(mesh, samples, seed)), cell_(std::max(0.5, 0.5 * max_size_mm)) {
  const double area = mesh.surface_area();
  density_ = area > 0 ? static_cast<double>(samples_.size()) / area : 0;
  for (std::size_t i = 0; i < samples_.size(); ++i)
    cells_[pack(cell_of(samples_[i].position.cast<double>()))].push_back(static_cast<std::uint32_t>(i));
}

Eigen::Vector3i FlatnessTest::cell_of(const Eigen::Vector3d& p) const {
  return (p / cell_).array().floor().cast<int>();
}

std::int64_t FlatnessTest::pack(const Eigen::Vector3i& c) {
  return (static_cast<std::int64_t>(c.x() + (1 << 20)) << 42) | (static_cast<std::int64_t>(c.y() + (1 << 20)) << 21) |
         static_cast<std::int64_t>(c.z() + (1 << 20));
}

template <typename F>
void FlatnessTest::for_each_within(const Eigen::Vector3d& p, double radius, F&& f) const {
  const Eigen::Vector3i c = cell_of(p);
  const int r = static_cast<int>(std::ceil(radius / cell_));
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const auto it = cells_.find(pack(c + Eigen::Vector3i(dx, dy, dz)));
        if (it == cells_.end()) continue;
        for (const std::uint32_t i : it->second)
          if ((samples_[i].position.cast<double>() - p).norm() <= radius) f(samples_[i]);
      }
}

std::optional<MarkerPlacement> FlatnessTest::fit(std::size_t index, double size_mm,
                                                 const FlatnessConfig& config) const {
  if (index >= samples_.size() || !(size_mm > 0)) return std::nullopt;
  const Eigen::Vector3d p = samples_[index].position.cast<double>();
  const Eigen::Vector3d n = samples_[index].normal.cast<double>().normalized();
  if (config.exclude_underside && n.z() < -0.906) return std::nullopt;
  const double radius = 0.5 * size_mm;
  const double expected = density_ * std::numbers::pi * radius * radius;
  const double cos_max = std::cos(config.max_normal_angle);
  double max_height = 0;
  bool crease = false;
  int count = 0;
  Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
  for_each_within(p, radius, [&](const geometry::SurfaceSample& q) {
    const Eigen::Vector3d qn = q.normal.cast<double>();
    if (qn.dot(n) < cos_max) crease = true;
    max_height = std::max(max_height, std::abs((q.position.cast<double>() - p).dot(n)));
    mean_normal += qn;
    ++count;
  });
  if (crease || max_height > config.flatness * size_mm || count < 0.5 * expected) return std::nullopt;
  MarkerPlacement m;
  m.centre = p;
  m.normal = mean_normal.normalized();
  const Eigen::Vector3d up = std::abs(m.normal.z()) > 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  m.tangent = (up - up.dot(m.normal) * m.normal).normalized();
  m.size = size_mm;
  return m;
}

}  // namespace fabmark::markers
