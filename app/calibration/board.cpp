// SPDX-License-Identifier: MIT
#include "app/calibration/board.hpp"

namespace fabmark::calibration {

std::vector<Eigen::Vector3d> board_points(BoardSize size, double square) noexcept {
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(size.corner_count()));
  for (int j = 0; j < size.rows; ++j) {
    for (int i = 0; i < size.columns; ++i) points.emplace_back(i * square, j * square, 0.0);
  }
  return points;
}

}  // namespace fabmark::calibration
