// SPDX-License-Identifier: MIT
// A marker layout: where the markers sit on one mesh, in model coordinates (mm).
// The inter-marker distance table (paper section 3.3, Fig. 4) is part of the
// layout: computed once, stored with it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace fabmark::markers {

struct MarkerPlacement {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // on the surface, mm
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // outward unit normal
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();  // in-plane orientation (unit, _|_ normal)
  double size = 10.0;                                  // s: the ring's outer diameter, mm

  [[nodiscard]] Eigen::Vector3d bitangent() const { return normal.cross(tangent); }
};

struct MarkerLayout {
  std::string mesh;  // the mesh file (or primitive name) the layout belongs to
  std::vector<MarkerPlacement> markers;
  // distances(i, j) = |centre_i - centre_j|, symmetric, zero diagonal.
  Eigen::MatrixXd distances;

  void compute_distances();
  // The mean of the marker centres (model mm; the origin for no markers): the
  // object's middle as its markers see it, the point a pose's velocity is taken at.
  [[nodiscard]] Eigen::Vector3d centroid() const noexcept;
};

}  // namespace fabmark::markers
