// SPDX-License-Identifier: MIT
#include "app/placement/candidate_sites.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace fabmark::placement {

Result<CandidateSites> make_candidate_sites(const geometry::TriangleMesh& mesh, const std::string& mesh_name,
                                            const SiteConfig& config) {
  if (!(config.size_min_mm > 0) || !(config.size_max_mm >= config.size_min_mm) || !(config.size_step_mm > 0)) {
    return Status::error(ErrorCode::invalid_argument,
                         "placement: marker sizes %.2f..%.2f mm (step %.2f) are not a range; need 0 < min <= max",
                         config.size_min_mm, config.size_max_mm, config.size_step_mm);
  }
  if (config.stride < 1 || config.neighbours < 1) {
    return Status::error(ErrorCode::invalid_argument, "placement: site stride and neighbour count must be >= 1");
  }
  const markers::FlatnessTest surface(mesh, config.samples, config.seed, config.size_max_mm);
  if (surface.samples().empty()) {
    return Status::error(ErrorCode::invalid_argument, "placement: %s has no surface", mesh_name.c_str());
  }
  CandidateSites out;
  out.size_min_mm = config.size_min_mm;
  out.size_max_mm = config.size_max_mm;
  for (std::size_t i = 0; i < surface.samples().size(); i += static_cast<std::size_t>(config.stride)) {
    CandidateSite site;
    for (double s = config.size_min_mm; s <= config.size_max_mm + 1e-9; s += config.size_step_mm) {
      auto m = surface.fit(i, s, config.surface);
      if (!m) break;  // every size up to max_size passes
      site.marker = *m;
      site.max_size_mm = s;
    }
    if (site.max_size_mm > 0) out.sites.push_back(site);
  }
  if (out.sites.size() < 4) {
    return Status::error(ErrorCode::invalid_argument,
                         "placement: %s has %zu sites flat enough for %.1f mm markers; a pose needs at least 3 "
                         "markers and the search more sites than that",
                         mesh_name.c_str(), out.sites.size(), config.size_min_mm);
  }
  // Nearest neighbours by brute force: a few thousand sites, done once.
  const std::size_t n = out.sites.size();
  out.neighbour_count = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(config.neighbours), n - 1));
  out.neighbours.resize(n * static_cast<std::size_t>(out.neighbour_count));
  std::vector<std::pair<double, std::uint32_t>> by_distance(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j)
      by_distance[j] = {j == i ? 1e300 : (out.sites[i].marker.centre - out.sites[j].marker.centre).squaredNorm(),
                        static_cast<std::uint32_t>(j)};
    std::partial_sort(by_distance.begin(), by_distance.begin() + out.neighbour_count, by_distance.end());
    for (int k = 0; k < out.neighbour_count; ++k)
      out.neighbours[i * static_cast<std::size_t>(out.neighbour_count) + static_cast<std::size_t>(k)] =
          by_distance[static_cast<std::size_t>(k)].second;
  }
  return out;
}

}  // namespace fabmark::placement
