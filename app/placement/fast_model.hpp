// SPDX-License-Identifier: MIT
// The fast validity model: the paper's question "is the pose estimated correctly
// from this viewpoint?" (section 3.2.2) answered from geometry alone, so the
// genetic search can afford millions of evaluations. A viewpoint is valid when
//   1. visible: at least `min_markers` markers are detectable in both IR cameras
//      (the visibility table: in the image, facing, unoccluded, large enough);
//   2. conditioned: their centres are not nearly collinear (the middle principal
//      spread, sqrt of the covariance's middle eigenvalue, at least
//      `min_spread_mm`), so the rigid fit fixes all three rotations;
//   3. unique: no other assignment of the visible markers to the layout's markers
//      matches their distance pattern within `distance_tolerance_mm` and fits
//      rigidly (RMS at most `max_fit_rms_mm`) with a pose that differs from the
//      truth (`distinct_*`): exactly the alternative answer that makes the
//      tracker's identification (registration/identification.hpp) ambiguous or
//      wrong. Mirror images match distances but fail the rigid fit, as there; a
//      rival that turns a marker over (`max_normal_turn_deg`) fails the
//      tracker's facing check, so it is no rival here either.
//   4. not confusable (several objects): no assignment to another object's markers
//      matches and fits the same way.
// The tolerance is the identifier's (1.2 mm); the sweep of `fabmark eval
// placement --sweep` found no better one.
// faithful_validity.hpp answers the same question by rendering and tracking;
// `fabmark eval placement` measures how often the two agree.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "app/placement/candidate_sites.hpp"
#include "app/placement/genome.hpp"
#include "app/placement/visibility_table.hpp"

namespace fabmark::placement {

struct FastConfig {
  int min_markers = 3;
  double min_spread_mm = 1;
  double distance_tolerance_mm = 1.2;
  double max_fit_rms_mm = 1.0;
  double distinct_rotation_rad = 0.05;
  double distinct_translation_mm = 3;
  int max_search_steps = 20000;  // per viewpoint; beyond it the viewpoint counts as ambiguous
  // Start each rival search from the visible pair whose distance is rarest in the
  // target layout (a sorted distance index); false: try every first pair (the
  // plain search, kept as the reference the benchmark and a test compare with).
  bool pair_index = true;
  // A rival assignment the tracker would refuse for facing: identification drops a
  // pose that turns a marker more than 85 degrees from the camera
  // (registration/identification.hpp), and a visible marker faces the camera within
  // about 75 (`fabmark eval detection`: 0-19 % found at 80), so a rival that turns
  // some marker's normal more than 85 + 75 = 160 degrees from the visible marker's
  // own is no rival. Viewpoint-free, so verdicts stay cached by visible set.
  double max_normal_turn_deg = 160;
};

enum class Verdict : std::uint8_t { valid, too_few, degenerate, ambiguous, confusable };
const char* to_string(Verdict v) noexcept;

// Marker centres of one object's layout with their distance table.
struct PointSet {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // per point, unit; empty when unknown (no facing test)
  std::vector<float> distances;          // n x n
  // All pairs i < j sorted by distance, and for each pair the window of sorted
  // pairs within the tolerance of its distance (built by index()).
  std::vector<float> sorted_distance;
  std::vector<std::uint16_t> sorted_a, sorted_b;
  std::vector<std::uint16_t> window_lo, window_hi;  // n x n, for i < j
  void index(double tolerance_mm);
  static PointSet of(const CandidateSites& sites, const Genome& genome);
  static PointSet of(std::span<const Eigen::Vector3d> points);
};

class FastModel {
 public:
  static constexpr int kMaxMarkers = 64;

  FastModel(const CandidateSites& sites, const VisibilityTable& table, const FastConfig& config);

  // Per-thread working memory, sized once.
  struct Scratch {
    std::vector<std::uint64_t> masks;       // per viewpoint: visible genes
    std::vector<std::uint64_t> sure_masks;  // per viewpoint: surely detected genes
    std::vector<std::uint64_t> cache_keys;  // open addressing, mask -> verdict
    std::vector<std::uint8_t> cache_values;
    std::vector<int> order;
  };
  [[nodiscard]] Scratch make_scratch() const;

  // `others`: the other objects' layouts (several-object placement), may be empty.
  // `verdicts`, when not empty, receives one verdict per viewpoint, and `visible`
  // the visible marker count per viewpoint.
  Fitness evaluate(const Genome& genome, std::span<const PointSet> others, Scratch& scratch,
                   std::span<Verdict> verdicts = {}, std::span<int> visible = {}) const;

  [[nodiscard]] std::size_t viewpoints() const noexcept { return table_.viewpoints(); }
  [[nodiscard]] const FastConfig& config() const noexcept { return config_; }

 private:
  Verdict judge(const PointSet& own, const int* visible, int k, std::span<const PointSet> others) const;
  bool has_rival(const PointSet& own, const int* visible, int k, const PointSet& target, bool same) const;
  bool has_rival_indexed(const PointSet& own, const int* visible, int k, const PointSet& target, bool same) const;

  const CandidateSites& sites_;
  const VisibilityTable& table_;
  FastConfig config_;
};

}  // namespace fabmark::placement
