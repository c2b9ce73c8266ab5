// SPDX-License-Identifier: MIT
#include "app/markers/spread.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "app/geometry/surface_sampling.hpp"

namespace fabmark::markers {
namespace {

// A uniform grid over the samples for radius queries.
class SampleGrid {
 public:
  SampleGrid(const std::vector<geometry::SurfaceSample>& samples, double cell) : samples_(samples), cell_(cell) {
    for (std::size_t i = 0; i < samples.size(); ++i) cells_[key(samples[i].position.cast<double>())].push_back(i);
  }
  template <typename F>
  void for_each_within(const Eigen::Vector3d& p, double radius, F&& f) const {
    const Eigen::Vector3i c = cell_of(p);
    const int r = static_cast<int>(std::ceil(radius / cell_));
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const auto it = cells_.find(pack(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::size_t i : it->second)
            if ((samples_[i].position.cast<double>() - p).norm() <= radius) f(samples_[i]);
        }
  }

 private:
  [[nodiscard]] Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static std::int64_t pack(const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x() + (1 << 20)) << 42) | (static_cast<std::int64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<std::int64_t>(c.z() + (1 << 20));
  }
  [[nodiscard]] std::int64_t key(const Eigen::Vector3d& p) const { return pack(cell_of(p)); }

  const std::vector<geometry::SurfaceSample>& samples_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

Result<MarkerLayout> spread_markers(const geometry::TriangleMesh& mesh, const std::string& mesh_name,
                                    const SpreadConfig& config) {
  if (config.markers < 3) {
    return Status::error(ErrorCode::invalid_argument, "spread: %d markers; a pose needs at least 3", config.markers);
  }
  if (!(config.size_mm > 0)) return Status::error(ErrorCode::invalid_argument, "spread: marker size must be > 0 mm");
  const auto samples = geometry::sample_surface(mesh, config.samples, config.seed);
  if (samples.empty())
    return Status::error(ErrorCode::invalid_argument, "spread: %s has no surface", mesh_name.c_str());
  const double radius = 0.5 * config.size_mm;
  const double density = static_cast<double>(samples.size()) / mesh.surface_area();
  const double expected = density * std::numbers::pi * radius * radius;
  const double cos_max = std::cos(config.max_normal_angle);
  const SampleGrid grid(samples, radius);

  // Candidates: every 4th sample is enough for placement; all samples check flatness.
  std::vector<MarkerPlacement> candidates;
  for (std::size_t i = 0; i < samples.size(); i += 4) {
    const Eigen::Vector3d p = samples[i].position.cast<double>();
    const Eigen::Vector3d n = samples[i].normal.cast<double>().normalized();
    if (config.exclude_underside && n.z() < -0.906) continue;
    double max_height = 0;
    bool crease = false;
    int count = 0;
    Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
    grid.for_each_within(p, radius, [&](const geometry::SurfaceSample& q) {
      const Eigen::Vector3d qn = q.normal.cast<double>();
      if (qn.dot(n) < cos_max) crease = true;
      max_height = std::max(max_height, std::abs((q.position.cast<double>() - p).dot(n)));
      mean_normal += qn;
      ++count;
    });
    if (crease || max_height > config.flatness * config.size_mm || count < 0.5 * expected) continue;
    MarkerPlacement m;
    m.centre = p;
    m.normal = mean_normal.normalized();
    const Eigen::Vector3d up = std::abs(m.normal.z()) > 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
    m.tangent = (up - up.dot(m.normal) * m.normal).normalized();
    m.size = config.size_mm;
    candidates.push_back(m);
  }
  if (candidates.size() < static_cast<std::size_t>(config.markers)) {
    return Status::error(ErrorCode::invalid_argument,
                         "spread: %s has %zu surface points flat enough for %.1f mm markers; need %d",
                         mesh_name.c_str(), candidates.size(), config.size_mm, config.markers);
  }
  // Farthest-point sampling, seeded by the candidate nearest the candidates' centroid.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : candidates) centroid += c.centre;
  centroid /= static_cast<double>(candidates.size());
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  for (std::size_t i = 1; i < candidates.size(); ++i)
    if ((candidates[i].centre - centroid).norm() < (candidates[next].centre - centroid).norm()) next = i;
  MarkerLayout layout;
  layout.mesh = mesh_name;
  for (int k = 0; k < config.markers; ++k) {
    if (k > 0 && nearest[next] < 1.2 * config.size_mm) {
      return Status::error(ErrorCode::invalid_argument,
                           "spread: %s: marker %d would be %.1f mm from another; %d markers of %.1f mm do not fit",
                           mesh_name.c_str(), k, nearest[next], config.markers, config.size_mm);
    }
    layout.markers.push_back(candidates[next]);
    for (std::size_t i = 0; i < candidates.size(); ++i)
      nearest[i] = std::min(nearest[i], (candidates[i].centre - candidates[next].centre).norm());
    next = static_cast<std::size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
  }
  layout.compute_distances();
  return layout;
}

}  // namespace fabmark::markers
