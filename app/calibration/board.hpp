// SPDX-License-Identifier: MIT
// The calibration target: a chessboard described by its inner corners, and the
// board-frame coordinates of those corners in the order the detector reports them.
//
// Order (the same as OpenCV's findChessboardCorners and calibrateCamera examples):
// row-major, index = j * columns + i, corner (i, j) at (i * square, j * square, 0)
// in the board frame, i = 0..columns-1 along a row, j = 0..rows-1 across rows.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace fabmark::calibration {

struct BoardSize {
  int columns = 9;  // inner corners per row
  int rows = 6;     // rows of inner corners
  [[nodiscard]] int corner_count() const noexcept { return columns * rows; }
};

// Board-frame points (z = 0) of every inner corner, in detector order.
std::vector<Eigen::Vector3d> board_points(BoardSize size, double square) noexcept;

}  // namespace fabmark::calibration
