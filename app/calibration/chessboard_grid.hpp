// SPDX-License-Identifier: MIT
// Stage 2 of chessboard detection: from dark quads to an ordered grid of inner
// corners. Two dark squares of a chessboard meet at exactly one corner, so a
// vertex of one quad lying close to a vertex of another marks an inner corner.
// Walking these links gives every quad a cell on an integer lattice (dark cells
// all have the same parity); the linked lattice points are the inner corners.
//
// The grid is accepted only if one connected group of quads has exactly
// columns x rows linked lattice points spanning a rectangle of that size; a
// hole (a lost square) is filled from the vertices of its neighbours, but a
// larger or smaller extent is "not found", never a guess. Filled corners are
// flagged so the detector can check them in the image (chessboard_checks.hpp).
//
// Ordering (OpenCV's findChessboardCorners convention, checked against its
// output on OpenCV's sample images): rows have `columns` corners; the board
// axes (i along a row, j across rows) have the image's handedness, so
// (p[columns-1] - p[0]) x (p[(rows-1)*columns] - p[0]) > 0 with y down; and of
// the two orderings left (a 180-degree turn apart), corner 0 is the one whose
// outer corner square is dark. When columns + rows is even the board looks the
// same after a half turn and colour cannot decide; corner 0 is then the
// candidate nearer the top of the image (smaller y), as OpenCV does for boards
// with even sides.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "app/calibration/board.hpp"
#include "app/calibration/chessboard_quads.hpp"

namespace fabmark::calibration {

// A connected group of linked quads and its lattice extent in inner corners
// (longer side first), for "not found" messages.
struct LinkedGroup {
  int long_side = 0;
  int short_side = 0;
  std::size_t corners = 0;  // with holes filled
};

struct GridSearch {
  std::optional<std::vector<Eigen::Vector2d>> corners;  // unrefined, detector order
  std::vector<bool> filled;                             // per corner: filled into a hole
  std::vector<LinkedGroup> groups;                      // every group with two or more corners
};

GridSearch assemble_grid(const std::vector<Quad>& quads, BoardSize size);

}  // namespace fabmark::calibration
