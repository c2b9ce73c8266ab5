// SPDX-License-Identifier: MIT
#include "app/registration/identification.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace fabmark::registration {

const char* to_string(IdentificationStatus s) noexcept {
  switch (s) {
    case IdentificationStatus::identified: return "identified";
    case IdentificationStatus::ambiguous: return "ambiguous";
    case IdentificationStatus::not_found: return "not_found";
  }
  return "?";
}

MarkerIdentifier::MarkerIdentifier(const markers::MarkerLayout& layout, const IdentificationConfig& config)
    : config_(config) {
  for (const auto& m : layout.markers) model_.push_back(m.centre), model_normals_.push_back(m.normal);
  min_view_cos_ = std::cos(config.max_view_angle_deg * std::numbers::pi / 180.0);
  const auto n = static_cast<Eigen::Index>(model_.size());
  model_distances_.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      model_distances_(i, j) = (model_[static_cast<std::size_t>(i)] - model_[static_cast<std::size_t>(j)]).norm();
  nodes_.reserve(kMaxNodes);
  adjacency_.resize(kMaxNodes);
  node_of_.resize(static_cast<std::size_t>(kMaxMeasured) * model_.size());
  measured_distances_.resize(static_cast<std::size_t>(kMaxMeasured * kMaxMeasured));
  assignment_.resize(kMaxMeasured);
}

bool MarkerIdentifier::distinct(const geometry::RigidTransform& a, const geometry::RigidTransform& b) const {
  return a.rotation_angle_to(b) > config_.distinct_rotation_rad || (a.t - b.t).norm() > config_.distinct_translation_mm;
}

void MarkerIdentifier::build_graph(std::span<const Eigen::Vector3d> measured) {
  const int n = static_cast<int>(measured.size());
  const int m = static_cast<int>(model_.size());
  const double tol = config_.distance_tolerance_mm;
  for (int s = 0; s < n; ++s)
    for (int t = 0; t < n; ++t)
      measured_distances_[static_cast<std::size_t>(s * kMaxMeasured + t)] =
          (measured[static_cast<std::size_t>(s)] - measured[static_cast<std::size_t>(t)]).norm();
  nodes_.clear();
  std::fill(node_of_.begin(), node_of_.end(), -1);
  // Candidate pruning (paper section 3.3), by support rather than unanimity.
  for (int s = 0; s < n; ++s) {
    for (int u = 0; u < m; ++u) {
      int support = 0;
      for (int t = 0; t < n; ++t) {
        if (t == s) continue;
        const double d = measured_distances_[static_cast<std::size_t>(s * kMaxMeasured + t)];
        for (int v = 0; v < m; ++v) {
          if (v != u && std::abs(model_distances_(u, v) - d) <= tol) {
            ++support;
            break;
          }
        }
      }
      if (support < config_.min_support || static_cast<int>(nodes_.size()) >= kMaxNodes) continue;
      node_of_[static_cast<std::size_t>(s * m + u)] = static_cast<int>(nodes_.size());
      nodes_.push_back({s, u});
    }
  }
  const auto count = nodes_.size();
  for (std::size_t a = 0; a < count; ++a) adjacency_[a].reset();
  for (std::size_t a = 0; a < count; ++a) {
    const Node na = nodes_[a];
    for (std::size_t b = a + 1; b < count; ++b) {
      const Node nb = nodes_[b];
      if (na.measured == nb.measured || na.model == nb.model) continue;
      const double d = measured_distances_[static_cast<std::size_t>(na.measured * kMaxMeasured + nb.measured)];
      if (std::abs(model_distances_(na.model, nb.model) - d) > tol) continue;
      adjacency_[a].set(b);
      adjacency_[b].set(a);
    }
  }
}

void MarkerIdentifier::expand(int depth, Bits& P, Bits& X) {
  if (++steps_ > config_.max_search_steps) return;
  if (P.none()) {
    if (X.none() && depth >= config_.min_markers) {
      // A maximal clique: validate by a rigid fit (mirror images fail here).
      std::array<Eigen::Vector3d, kMaxMeasured> model_pts, measured_pts;
      for (int k = 0; k < depth; ++k) {
        const Node nd = nodes_[static_cast<std::size_t>(clique_[k])];
        model_pts[static_cast<std::size_t>(k)] = model_[static_cast<std::size_t>(nd.model)];
        measured_pts[static_cast<std::size_t>(k)] = measured_[static_cast<std::size_t>(nd.measured)];
      }
      const auto fit = geometry::fit_similarity<3>(
          std::span<const Eigen::Vector3d>(model_pts.data(), static_cast<std::size_t>(depth)),
          std::span<const Eigen::Vector3d>(measured_pts.data(), static_cast<std::size_t>(depth)), false);
      if (!fit) return;
      const double rms = std::sqrt(fit->mean_squared_error);
      if (rms > config_.max_fit_rms_mm) return;
      // Every marker of the assignment must face the camera that saw it.
      for (int k = 0; k < depth; ++k) {
        const Node nd = nodes_[static_cast<std::size_t>(clique_[k])];
        const Eigen::Vector3d n = fit->R * model_normals_[static_cast<std::size_t>(nd.model)];
        const Eigen::Vector3d& X = measured_[static_cast<std::size_t>(nd.measured)];
        if (-n.dot(X) < min_view_cos_ * X.norm()) return;
      }
      Clique c;
      c.size = depth;
      c.rms = rms;
      c.pose = {fit->R, fit->t};
      std::copy(clique_, clique_ + depth, c.nodes);
      if (c.size > best_size_) {
        // A larger assignment: the smaller ones are no rivals.
        best_size_ = c.size;
        ties_[0] = c;
        tie_count_ = 1;
        ties_overflow_ = false;
      } else if (c.size == best_size_) {
        int same = -1;
        for (int k = 0; k < tie_count_ && same < 0; ++k)
          if (!distinct(c.pose, ties_[k].pose)) same = k;
        if (same >= 0) {
          if (c.rms < ties_[same].rms) ties_[same] = c;
        } else if (tie_count_ < kMaxTies) {
          ties_[tie_count_++] = c;
        } else {
          ties_overflow_ = true;
        }
      }
    }
    return;
  }
  // Bound: even taking all of P cannot reach the best size (ties are explored:
  // an equally large rival makes the answer ambiguous).
  if (depth + static_cast<int>(P.count()) < std::max(best_size_, config_.min_markers)) return;
  // Pivot: the vertex of P u X with most neighbours in P (Tomita et al. 2006).
  const std::size_t count = nodes_.size();
  std::size_t pivot = 0, pivot_degree = 0;
  bool have_pivot = false;
  for (std::size_t u = 0; u < count; ++u) {
    if (!P.test(u) && !X.test(u)) continue;
    const std::size_t deg = (P & adjacency_[u]).count();
    if (!have_pivot || deg > pivot_degree) pivot = u, pivot_degree = deg, have_pivot = true;
  }
  Bits candidates = P & ~adjacency_[pivot];
  for (std::size_t v = 0; v < count; ++v) {
    if (!candidates.test(v)) continue;
    if (depth >= kMaxMeasured) return;
    clique_[depth] = static_cast<int>(v);
    Bits P2 = P & adjacency_[v];
    Bits X2 = X & adjacency_[v];
    expand(depth + 1, P2, X2);
    P.reset(v);
    X.set(v);
    if (steps_ > config_.max_search_steps) return;
  }
}

Identification MarkerIdentifier::identify(std::span<const Eigen::Vector3d> measured) {
  Identification out;
  measured_count_ = std::min(measured.size(), static_cast<std::size_t>(kMaxMeasured));
  measured_ = measured.first(measured_count_);
  std::fill(assignment_.begin(), assignment_.end(), -1);
  if (static_cast<int>(measured_count_) < config_.min_markers) return out;
  build_graph(measured_);
  tie_count_ = best_size_ = 0;
  ties_overflow_ = false;
  steps_ = 0;
  Bits P, X;
  for (std::size_t i = 0; i < nodes_.size(); ++i) P.set(i);
  expand(0, P, X);
  out.search_steps = steps_;
  if (steps_ > config_.max_search_steps || best_size_ < config_.min_markers || tie_count_ == 0) return out;
  // The lowest residual first.
  std::sort(ties_, ties_ + tie_count_, [](const Clique& a, const Clique& b) { return a.rms < b.rms; });
  out.markers = best_size_;
  out.fit_rms_mm = ties_[0].rms;
  out.pose = ties_[0].pose;
  if (tie_count_ > 1 || ties_overflow_) {
    out.status = IdentificationStatus::ambiguous;
    return out;
  }
  choose_candidate(0);
  out.status = IdentificationStatus::identified;
  return out;
}

void MarkerIdentifier::choose_candidate(int k) noexcept {
  std::fill(assignment_.begin(), assignment_.end(), -1);
  const Clique& c = ties_[k];
  for (int i = 0; i < c.size; ++i) {
    const Node nd = nodes_[static_cast<std::size_t>(c.nodes[i])];
    assignment_[static_cast<std::size_t>(nd.measured)] = nd.model;
  }
}

}  // namespace fabmark::registration
