// SPDX-License-Identifier: MIT
// Stage 3 of chessboard detection: image checks that keep a wrong grid from
// being reported. Both look at the four squares around a point, sampled on the
// diagonals of the local grid axes: at an inner corner of a chessboard the two
// diagonal pairs have opposite colours (a saddle); at the outer corner of an
// edge square, or on the white margin, they do not.
//  - Corners filled into a hole of the grid (from one quad's vertex) must be
//    real corners: saddles inside the grid; on an edge line, the two squares
//    just beyond (possibly narrow edge squares) must differ in colour. A stray
//    blob linked to the board's edge otherwise passes the board's outline off
//    as a row of corners; beyond the outline lies margin or background.
//  - The row of points one step beyond each side of the grid must not be
//    saddles: if it is, the board has more corners than asked for and one
//    binarisation lost its edge row of (often narrow) squares.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "app/calibration/board.hpp"

namespace fabmark::calibration {

// `corners`: refined, detector order; `filled[k]` marks corners that came from
// a single quad vertex. `grey`: the 8-bit image the corners were refined on.
bool filled_corners_are_plausible(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& corners,
                                  const std::vector<bool>& filled, BoardSize size);

// True when a side of the grid has a further row of chessboard corners.
bool board_continues(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& corners, BoardSize size);

}  // namespace fabmark::calibration
