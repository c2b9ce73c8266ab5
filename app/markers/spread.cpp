// SPDX-License-Identifier: MIT
#include "app/markers/spread.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fabmark::markers {

Result<MarkerLayout> spread_markers(const geometry::TriangleMesh& mesh, const std::string& mesh_name,
                                    const SpreadConfig& config) {
  if (config.markers < 3) {
    return Status::error(ErrorCode::invalid_argument, "spread: %d markers; a pose needs at least 3", config.markers);
  }
  if (!(config.size_mm > 0)) return Status::error(ErrorCode::invalid_argument, "spread: marker size must be > 0 mm");
  const FlatnessTest surface(mesh, config.samples, config.seed, config.size_mm);
  if (surface.samples().empty())
    return Status::error(ErrorCode::invalid_argument, "spread: %s has no surface", mesh_name.c_str());
  // Candidates: every 4th sample is enough for placement; all samples check flatness.
  std::vector<MarkerPlacement> candidates;
  for (std::size_t i = 0; i < surface.samples().size(); i += 4)
    if (auto m = surface.fit(i, config.size_mm, config.surface)) candidates.push_back(*m);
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
