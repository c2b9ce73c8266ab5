// SPDX-License-Identifier: MIT
#include "app/placement/genome.hpp"

#include <algorithm>

#include "app/placement/rng.hpp"

namespace fabmark::placement {

bool fits(const Genome& g, const CandidateSites& sites, const Gene& gene, std::size_t skip, double gap_mm) {
  for (std::size_t i = 0; i < g.size(); ++i)
    if (i != skip && overlaps(sites, g[i], gene, gap_mm)) return false;
  return true;
}

bool add_random_gene(Genome& g, const CandidateSites& sites, double gap_mm, Rng& rng, int tries) {
  for (int t = 0; t < tries; ++t) {
    Gene gene;
    gene.site = rng.below(static_cast<std::uint32_t>(sites.sites.size()));
    gene.size_mm = static_cast<float>(rng.uniform(sites.size_min_mm, sites.sites[gene.site].max_size_mm));
    if (fits(g, sites, gene, g.size(), gap_mm)) {
      g.push_back(gene);
      return true;
    }
  }
  return false;
}

Genome random_genome(const CandidateSites& sites, int count, double gap_mm, Rng& rng) {
  Genome g;
  while (static_cast<int>(g.size()) < count && add_random_gene(g, sites, gap_mm, rng)) {
  }
  return g;
}

Genome nearest_genome(const CandidateSites& sites, const markers::MarkerLayout& layout) {
  Genome g;
  for (const auto& m : layout.markers) {
    std::size_t best = 0;
    double best_d = 1e300;
    for (std::size_t s = 0; s < sites.sites.size(); ++s) {
      const double d = (sites.sites[s].marker.centre - m.centre).squaredNorm();
      if (d < best_d) best_d = d, best = s;
    }
    const double size = std::clamp(m.size, sites.size_min_mm, sites.sites[best].max_size_mm);
    g.push_back({static_cast<std::uint32_t>(best), static_cast<float>(size)});
  }
  return g;
}

markers::MarkerLayout to_layout(const CandidateSites& sites, const Genome& genome, const std::string& mesh_name) {
  markers::MarkerLayout layout;
  layout.mesh = mesh_name;
  for (const Gene& g : genome) {
    markers::MarkerPlacement m = sites.sites[g.site].marker;
    m.size = g.size_mm;
    layout.markers.push_back(m);
  }
  layout.compute_distances();
  return layout;
}

}  // namespace fabmark::placement
