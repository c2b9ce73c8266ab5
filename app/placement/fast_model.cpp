// SPDX-License-Identifier: MIT
#include "app/placement/fast_model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#include "app/geometry/rigid_transform.hpp"

namespace fabmark::placement {
namespace {

constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser: spreads a mask over the cache
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Depth-first search for an assignment of the visible points to target points
// with matching distances; on each complete one, `accept` decides.
struct RivalSearch {
  const PointSet& own;
  const int* visible = nullptr;
  int k = 0;
  const PointSet& target;
  bool same = false;
  const FastConfig& config;
  int steps = 0;
  int assignment[FastModel::kMaxMarkers] = {};
  bool used[FastModel::kMaxMarkers] = {};

  [[nodiscard]] float own_d(int a, int b) const {
    return own
        .distances[static_cast<std::size_t>(visible[a]) * own.points.size() + static_cast<std::size_t>(visible[b])];
  }
  [[nodiscard]] float target_d(int u, int v) const {
    return target.distances[static_cast<std::size_t>(u) * target.points.size() + static_cast<std::size_t>(v)];
  }

  bool accept() const {
    if (same) {
      bool identity = true;
      for (int j = 0; j < k && identity; ++j) identity = assignment[j] == visible[j];
      if (identity) return false;
    }
    Eigen::Vector3d model[FastModel::kMaxMarkers], measured[FastModel::kMaxMarkers];
    for (int j = 0; j < k; ++j) {
      model[j] = target.points[static_cast<std::size_t>(assignment[j])];
      measured[j] = own.points[static_cast<std::size_t>(visible[j])];
    }
    const auto fit = geometry::fit_rigid(std::span<const Eigen::Vector3d>(model, static_cast<std::size_t>(k)),
                                         std::span<const Eigen::Vector3d>(measured, static_cast<std::size_t>(k)));
    if (!fit) return false;
    double sum = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int j = 0; j < k; ++j) {
      sum += (fit->apply(model[j]) - measured[j]).squaredNorm();
      centroid += measured[j];
    }
    if (std::sqrt(sum / k) > config.max_fit_rms_mm) return false;  // a mirror image, or no rigid match
    if (!own.normals.empty() && !target.normals.empty()) {
      const double min_cos = std::cos(config.max_normal_turn_deg * std::numbers::pi / 180.0);
      for (int j = 0; j < k; ++j) {
        const Eigen::Vector3d turned = fit->R * target.normals[static_cast<std::size_t>(assignment[j])];
        if (turned.dot(own.normals[static_cast<std::size_t>(visible[j])]) < min_cos) return false;
      }
    }
    if (!same) return true;  // another object: confusable
    // The truth maps every visible marker to itself: the identity pose.
    centroid /= k;
    const double moved = (fit->inverse().apply(centroid) - centroid).norm();
    return fit->rotation_angle_to({}) > config.distinct_rotation_rad || moved > config.distinct_translation_mm;
  }

  bool extend(int j) {
    if (++steps > config.max_search_steps) return true;  // undecided: count as ambiguous
    if (j == k) return accept();
    const int m = static_cast<int>(target.points.size());
    const float tol = static_cast<float>(config.distance_tolerance_mm);
    for (int w = 0; w < m; ++w) {
      if (used[w]) continue;
      bool consistent = true;
      for (int i = 0; i < j && consistent; ++i) consistent = std::abs(target_d(assignment[i], w) - own_d(i, j)) <= tol;
      if (!consistent) continue;
      assignment[j] = w;
      used[w] = true;
      const bool found = extend(j + 1);
      used[w] = false;
      if (found) return true;
    }
    return false;
  }
};

}  // namespace

const char* to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::valid: return "valid";
    case Verdict::too_few: return "too few markers";
    case Verdict::degenerate: return "collinear markers";
    case Verdict::ambiguous: return "ambiguous";
    case Verdict::confusable: return "confusable with another object";
  }
  return "?";
}

PointSet PointSet::of(std::span<const Eigen::Vector3d> points) {
  PointSet s;
  s.points.assign(points.begin(), points.end());
  const std::size_t n = points.size();
  s.distances.resize(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) s.distances[i * n + j] = static_cast<float>((points[i] - points[j]).norm());
  return s;
}

void PointSet::index(double tolerance_mm) {
  const std::size_t n = points.size();
  std::vector<std::uint32_t> order;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) order.push_back(static_cast<std::uint32_t>(i * n + j));
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    return distances[x] != distances[y] ? distances[x] < distances[y] : x < y;
  });
  sorted_distance.resize(order.size());
  sorted_a.resize(order.size());
  sorted_b.resize(order.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    sorted_distance[r] = distances[order[r]];
    sorted_a[r] = static_cast<std::uint16_t>(order[r] / n);
    sorted_b[r] = static_cast<std::uint16_t>(order[r] % n);
  }
  window_lo.assign(n * n, 0);
  window_hi.assign(n * n, 0);
  const auto tol = static_cast<float>(tolerance_mm);
  std::size_t lo = 0, hi = 0;
  for (std::size_t r = 0; r < order.size(); ++r) {  // two pointers over the sorted distances
    while (sorted_distance[lo] < sorted_distance[r] - tol) ++lo;
    while (hi < order.size() && sorted_distance[hi] <= sorted_distance[r] + tol) ++hi;
    window_lo[order[r]] = static_cast<std::uint16_t>(lo);
    window_hi[order[r]] = static_cast<std::uint16_t>(hi);
  }
}

PointSet PointSet::of(const CandidateSites& sites, const Genome& genome) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(genome.size());
  for (const Gene& g : genome) points.push_back(sites.sites[g.site].marker.centre);
  PointSet s = of(points);
  for (const Gene& g : genome) s.normals.push_back(sites.sites[g.site].marker.normal);
  return s;
}

FastModel::FastModel(const CandidateSites& sites, const VisibilityTable& table, const FastConfig& config)
    : sites_(sites), table_(table), config_(config) {}

FastModel::Scratch FastModel::make_scratch() const {
  Scratch s;
  s.masks.resize(table_.viewpoints());
  s.sure_masks.resize(table_.viewpoints());
  const std::size_t cache = std::bit_ceil(std::max<std::size_t>(64, 4 * table_.viewpoints()));
  s.cache_keys.resize(cache);
  s.cache_values.resize(cache);
  s.order.resize(kMaxMarkers);
  return s;
}

bool FastModel::has_rival(const PointSet& own, const int* visible, int k, const PointSet& target, bool same) const {
  if (static_cast<int>(target.points.size()) < k) return false;
  RivalSearch search{own, visible, k, target, same, config_};
  return search.extend(0);
}

bool FastModel::has_rival_indexed(const PointSet& own, const int* visible, int k, const PointSet& target,
                                  bool same) const {
  if (static_cast<int>(target.points.size()) < k) return false;
  const std::size_t n = own.points.size();
  const auto tol = static_cast<float>(config_.distance_tolerance_mm);
  // The visible pair with the fewest distance-compatible pairs in the target.
  int best_p = 0, best_q = 1;
  std::size_t best_lo = 0, best_hi = target.sorted_distance.size() + 1;
  for (int p = 0; p < k; ++p)
    for (int q = p + 1; q < k; ++q) {
      const auto a = static_cast<std::size_t>(std::min(visible[p], visible[q]));
      const auto b = static_cast<std::size_t>(std::max(visible[p], visible[q]));
      std::size_t lo = 0, hi = 0;
      if (same) {
        lo = own.window_lo[a * n + b], hi = own.window_hi[a * n + b];
      } else {
        const float d = own.distances[a * n + b];
        lo = static_cast<std::size_t>(
            std::lower_bound(target.sorted_distance.begin(), target.sorted_distance.end(), d - tol) -
            target.sorted_distance.begin());
        hi = static_cast<std::size_t>(
            std::upper_bound(target.sorted_distance.begin(), target.sorted_distance.end(), d + tol) -
            target.sorted_distance.begin());
      }
      if (hi - lo < best_hi - best_lo) best_p = p, best_q = q, best_lo = lo, best_hi = hi;
    }
  // That pair first, then the others in their order.
  int reordered[kMaxMarkers];
  reordered[0] = visible[best_p];
  reordered[1] = visible[best_q];
  for (int j = 0, r = 2; j < k; ++j)
    if (j != best_p && j != best_q) reordered[r++] = visible[j];
  RivalSearch search{own, reordered, k, target, same, config_};
  for (std::size_t w = best_lo; w < best_hi; ++w) {
    const int u = target.sorted_a[w], v = target.sorted_b[w];
    for (int flip = 0; flip < 2; ++flip) {
      search.assignment[0] = flip ? v : u;
      search.assignment[1] = flip ? u : v;
      search.used[u] = search.used[v] = true;
      const bool found = search.extend(2);
      search.used[u] = search.used[v] = false;
      if (found) return true;
    }
  }
  return false;
}

Verdict FastModel::judge(const PointSet& own, const int* visible, int k, std::span<const PointSet> others) const {
  if (k < config_.min_markers) return Verdict::too_few;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int j = 0; j < k; ++j) mean += own.points[static_cast<std::size_t>(visible[j])];
  mean /= k;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int j = 0; j < k; ++j) {
    const Eigen::Vector3d d = own.points[static_cast<std::size_t>(visible[j])] - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov / k, Eigen::EigenvaluesOnly);
  if (std::sqrt(std::max(0.0, eig.eigenvalues()(1))) < config_.min_spread_mm) return Verdict::degenerate;
  auto rival = [&](const PointSet& target, bool same) {
    const std::size_t m = target.points.size();
    const bool indexed =
        config_.pair_index && target.sorted_distance.size() == m * (m - 1) / 2 && (!same || !own.window_lo.empty());
    return indexed ? has_rival_indexed(own, visible, k, target, same) : has_rival(own, visible, k, target, same);
  };
  if (rival(own, true)) return Verdict::ambiguous;
  for (const PointSet& other : others)
    if (rival(other, false)) return Verdict::confusable;
  return Verdict::valid;
}

Fitness FastModel::evaluate(const Genome& genome, std::span<const PointSet> others, Scratch& scratch,
                            std::span<Verdict> verdicts, std::span<int> visible) const {
  const std::size_t views = table_.viewpoints();
  const std::size_t n = std::min<std::size_t>(genome.size(), kMaxMarkers);
  std::fill(scratch.masks.begin(), scratch.masks.end(), 0);
  std::fill(scratch.sure_masks.begin(), scratch.sure_masks.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* row = table_.row(genome[i].site);
    const std::uint8_t* sure = table_.sure_row(genome[i].site);
    const std::uint8_t code = table_.code(genome[i].size_mm);
    const std::uint64_t bit = std::uint64_t{1} << i;
    std::uint64_t* masks = scratch.masks.data();
    std::uint64_t* sure_masks = scratch.sure_masks.data();
    for (std::size_t v = 0; v < views; ++v) {
      masks[v] |= row[v] <= code ? bit : 0;
      sure_masks[v] |= sure[v] <= code ? bit : 0;
    }
  }
  PointSet own = PointSet::of(sites_, genome);
  if (config_.pair_index) own.index(config_.distance_tolerance_mm);
  std::fill(scratch.cache_keys.begin(), scratch.cache_keys.end(), kEmpty);
  const std::size_t cache_mask = scratch.cache_keys.size() - 1;
  Fitness fitness;
  // A mask's verdict depends on the mask alone: cached for the evaluation.
  auto verdict_of = [&](std::uint64_t m) {
    const int k = std::popcount(m);
    if (k < config_.min_markers) return Verdict::too_few;
    std::size_t slot = mix(m) & cache_mask;
    while (scratch.cache_keys[slot] != kEmpty && scratch.cache_keys[slot] != m) slot = (slot + 1) & cache_mask;
    if (scratch.cache_keys[slot] == m) return static_cast<Verdict>(scratch.cache_values[slot]);
    int j = 0;
    for (std::uint64_t rest = m; rest; rest &= rest - 1)
      scratch.order[static_cast<std::size_t>(j++)] = std::countr_zero(rest);
    const Verdict verdict = judge(own, scratch.order.data(), k, others);
    scratch.cache_keys[slot] = m;
    scratch.cache_values[slot] = static_cast<std::uint8_t>(verdict);
    return verdict;
  };
  for (std::size_t v = 0; v < views; ++v) {
    const std::uint64_t m = scratch.masks[v];
    const int k = std::popcount(m);
    const Verdict verdict = verdict_of(m);
    if (verdict == Verdict::valid) {
      ++fitness.valid;
      const std::uint64_t sure = scratch.sure_masks[v] & m;
      fitness.robust += sure == m || verdict_of(sure) == Verdict::valid ? 1 : 0;
    }
    if (!verdicts.empty()) verdicts[v] = verdict;
    if (!visible.empty()) visible[v] = k;
  }
  return fitness;
}

}  // namespace fabmark::placement
