// SPDX-License-Identifier: MIT
// Marker identification by inter-marker distances (paper section 3.3, Fig. 4),
// made robust to spurious and missing points and honest about symmetric layouts.
//
//   candidates  for measured marker s, model marker u stays a candidate while at
//               least `min_support` other measured markers t have some model
//               marker v with |d_st^me - d_uv^mo| <= tolerance. The paper drops u
//               on the first unmatched t; counting support instead keeps the true
//               candidate when t is a spurious point.
//   search      the correspondences (s, u) are the nodes of a graph whose edges
//               join pairs consistent in distance (s != t, u != v,
//               |d_st - d_uv| <= tolerance); a consistent assignment is a clique,
//               and the largest one wins (Bron-Kerbosch with pivoting on bitsets,
//               bounded by `max_search_steps`).
//   validation  every maximal clique is fitted by Umeyama/Kabsch; distances are
//               blind to mirror images, the fit's residual is not. Under the
//               fitted pose every marker of the clique must face IR-left (its
//               layout normal within `max_view_angle_deg` of the direction to
//               the camera): a marker seen is never one on the far side, which
//               is what tells many three-marker triangles apart.
//   ambiguity   if another valid clique as large as the best implies a different
//               pose (rotation or translation beyond the thresholds), the answer
//               is `ambiguous`, never one of them.
//
// All buffers are sized at construction from the layout; identify() allocates
// nothing.
#pragma once

#include <Eigen/Core>
#include <bitset>
#include <span>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/markers/layout.hpp"

namespace fabmark::registration {

struct IdentificationConfig {
  double distance_tolerance_mm = 1.2;  // stereo error on a distance at 500 mm is ~0.3 mm
  double max_fit_rms_mm = 1.0;         // Kabsch residual of a valid assignment
  int min_markers = 3;                 // a rigid pose needs three non-collinear points
  int min_support = 2;
  double distinct_rotation_rad = 0.05;  // poses closer than this and
  double distinct_translation_mm = 3;   // this are the same answer
  int max_search_steps = 200000;        // Bron-Kerbosch calls; beyond it, not_found
  // A detected marker faces the camera: the detector finds none tilted past about
  // 80 degrees (`fabmark eval detection`: at 80 degrees 19 % flat, 0 % on balls),
  // so 85 leaves margin for the stereo fit's rotation error.
  double max_view_angle_deg = 85;
};

enum class IdentificationStatus { identified, ambiguous, not_found };
const char* to_string(IdentificationStatus s) noexcept;

struct Identification {
  IdentificationStatus status = IdentificationStatus::not_found;
  geometry::RigidTransform pose;  // Kabsch fit of the winning assignment (model -> left)
  int markers = 0;                // size of the winning assignment
  double fit_rms_mm = 0;
  int search_steps = 0;
};

class MarkerIdentifier {
 public:
  static constexpr int kMaxMeasured = 64;
  static constexpr int kMaxNodes = 1024;

  MarkerIdentifier(const markers::MarkerLayout& layout, const IdentificationConfig& config);

  Identification identify(std::span<const Eigen::Vector3d> measured);
  // Per measured point, the model marker it was identified as (-1: none); valid
  // after identify() returned `identified`.
  [[nodiscard]] std::span<const int> assignment() const noexcept { return {assignment_.data(), measured_count_}; }

  // After an ambiguous answer: the equally large assignments with distinct poses
  // (0 when there were more than can be kept, so none can be chosen by elimination).
  [[nodiscard]] int candidate_count() const noexcept { return ties_overflow_ ? 0 : tie_count_; }
  [[nodiscard]] const geometry::RigidTransform& candidate_pose(int k) const noexcept { return ties_[k].pose; }
  // Makes candidate k the answer: assignment() then gives its correspondences.
  void choose_candidate(int k) noexcept;

 private:
  using Bits = std::bitset<kMaxNodes>;
  struct Node {
    int measured, model;
  };
  struct Clique {
    int size = 0;
    double rms = 0;
    geometry::RigidTransform pose;
    int nodes[kMaxMeasured] = {};
  };
  void build_graph(std::span<const Eigen::Vector3d> measured);
  void expand(int depth, Bits& P, Bits& X);
  [[nodiscard]] bool distinct(const geometry::RigidTransform& a, const geometry::RigidTransform& b) const;

  IdentificationConfig config_;
  std::vector<Eigen::Vector3d> model_;
  std::vector<Eigen::Vector3d> model_normals_;
  double min_view_cos_ = 0;
  Eigen::MatrixXd model_distances_;
  std::vector<Node> nodes_;
  std::vector<Bits> adjacency_;
  std::vector<int> node_of_;  // [measured * model_count + model] -> node or -1
  std::vector<double> measured_distances_;
  std::vector<int> assignment_;
  std::size_t measured_count_ = 0;
  std::span<const Eigen::Vector3d> measured_;
  int clique_[kMaxMeasured] = {};
  int steps_ = 0;
  // The valid cliques of the largest size found, one per distinct pose (the lowest
  // residual of each); more than one is an ambiguous answer.
  static constexpr int kMaxTies = 8;
  Clique ties_[kMaxTies];
  int tie_count_ = 0, best_size_ = 0;
  bool ties_overflow_ = false;
};

}  // namespace fabmark::registration
