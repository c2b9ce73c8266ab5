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

}  // namespace fabmark::markers
