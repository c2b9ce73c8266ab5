// SPDX-License-Identifier: MIT
// The genetic placement's genes (paper section 3.2.2): one per marker, its location
// (a candidate site) and its size; an object's genome is a variable-length list of
// them, and an individual holds one genome per object being placed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "app/markers/layout.hpp"
#include "app/placement/candidate_sites.hpp"

namespace fabmark::placement {

struct Gene {
  std::uint32_t site = 0;  // index into CandidateSites::sites
  float size_mm = 0;       // in [size_min, site's max_size]
  friend bool operator==(const Gene&, const Gene&) = default;
};

using Genome = std::vector<Gene>;

// Valid viewpoints first (the paper's fitness), then `robust`: the valid
// viewpoints that stay valid on their surely detected markers alone (the
// visibility table's "sure" thresholds). A subset that identifies the pose
// uniquely keeps doing so whatever else is detected, so these viewpoints do not
// hang on a marker the detector may miss. Higher is better.
struct Fitness {
  int valid = 0;
  int robust = 0;
  // clang-tidy 14 takes the defaulted <=>'s comparison with 0 for a null pointer.
  friend auto operator<=>(const Fitness&, const Fitness&) = default;  // NOLINT(modernize-use-nullptr)
};

struct Individual {
  std::vector<Genome> genomes;  // one per object
  Fitness fitness;
  std::vector<Fitness> per_object;
};

// Two markers overlap when their centres are closer than the mean of their
// diameters plus `gap_mm` (rings must not touch to be detected apart).
inline bool overlaps(const CandidateSites& sites, const Gene& a, const Gene& b, double gap_mm) {
  const double d = (sites.sites[a.site].marker.centre - sites.sites[b.site].marker.centre).norm();
  return d < 0.5 * (a.size_mm + b.size_mm) + gap_mm;
}

// Whether `gene` keeps clear of every gene of `g` but the one at index `skip`.
bool fits(const Genome& g, const CandidateSites& sites, const Gene& gene, std::size_t skip, double gap_mm);

class Rng;
// Adds a gene at a random site with a random size in its range that overlaps
// none of `g`'s; false when `tries` draws found no room.
bool add_random_gene(Genome& g, const CandidateSites& sites, double gap_mm, Rng& rng, int tries = 200);
// Up to `count` random non-overlapping genes (fewer when the object is full).
Genome random_genome(const CandidateSites& sites, int count, double gap_mm, Rng& rng);

// A layout made elsewhere (the spread baseline, a file) on the sites: each marker
// moves to its nearest site, its size clamped to that site's range.
Genome nearest_genome(const CandidateSites& sites, const markers::MarkerLayout& layout);

// The marker layout a genome describes (distances computed).
markers::MarkerLayout to_layout(const CandidateSites& sites, const Genome& genome, const std::string& mesh_name);

}  // namespace fabmark::placement
