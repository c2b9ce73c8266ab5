// SPDX-License-Identifier: MIT
// Candidate marker sites for the genetic placement (paper section 3.2.2): where on
// the mesh a gene's marker may sit, and how large it may be there.
//
// Sites are every `stride`-th of `samples` area-uniform surface samples (so the
// sites themselves are area-uniform). A site is kept when a marker of at least
// `size_min_mm` passes the flatness test (app/markers/flatness.hpp) there; its
// `max_size_mm` is the largest of the sizes size_min, size_min + size_step, ...,
// size_max up to which every size passes (checked at each step: a bigger disk can
// reach a crease a smaller one does not). A gene's size is then any value in
// [size_min, max_size] of its site. Each site also lists its nearest other sites,
// the neighbourhood a mutation moves a marker within.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/geometry/mesh.hpp"
#include "app/markers/flatness.hpp"
#include "app/markers/layout.hpp"
#include "platform/status.hpp"

namespace fabmark::placement {

struct SiteConfig {
  double size_min_mm = 8;
  double size_max_mm = 14;
  double size_step_mm = 1;
  std::size_t samples = 40000;  // dense samples for the flatness test
  int stride = 5;               // every stride-th sample is a site
  int neighbours = 12;          // nearest sites a mutation may move to
  markers::FlatnessConfig surface;
  std::uint64_t seed = 1;
};

struct CandidateSite {
  markers::MarkerPlacement marker;  // centre, normal, tangent (size: max_size_mm)
  double max_size_mm = 0;
};

struct CandidateSites {
  std::vector<CandidateSite> sites;
  std::vector<std::uint32_t> neighbours;  // sites.size() x neighbour_count, nearest first
  int neighbour_count = 0;
  double size_min_mm = 0, size_max_mm = 0;

  [[nodiscard]] const std::uint32_t* neighbours_of(std::size_t site) const noexcept {
    return neighbours.data() + site * static_cast<std::size_t>(neighbour_count);
  }
};

Result<CandidateSites> make_candidate_sites(const geometry::TriangleMesh& mesh, const std::string& mesh_name,
                                            const SiteConfig& config);

}  // namespace fabmark::placement
