// SPDX-License-Identifier: MIT
#include "app/markers/layout.hpp"

namespace fabmark::markers {

void MarkerLayout::compute_distances() {
  const auto n = static_cast<Eigen::Index>(markers.size());
  distances.setZero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double d =
          (markers[static_cast<std::size_t>(i)].centre - markers[static_cast<std::size_t>(j)].centre).norm();
      distances(i, j) = distances(j, i) = d;
    }
  }
}

Eigen::Vector3d MarkerLayout::centroid() const noexcept {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& m : markers) c += m.centre;
  return markers.empty() ? c : Eigen::Vector3d(c / static_cast<double>(markers.size()));
}

}  // namespace fabmark::markers
