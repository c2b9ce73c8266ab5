// SPDX-License-Identifier: MIT
// Stage 1 of chessboard detection: the dark squares of a chessboard as convex
// quadrilaterals. A binarised image is dilated so that dark squares, which touch
// only at their corners, come apart into separate blobs; each blob's outline is
// simplified to four vertices. Vertices are ordered clockwise on screen (positive
// shoelace area with y pointing down) so later stages can rely on one handedness.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace fabmark::calibration {

struct Quad {
  std::array<Eigen::Vector2d, 4> vertices;  // clockwise on screen
  [[nodiscard]] Eigen::Vector2d centre() const noexcept {
    return (vertices[0] + vertices[1] + vertices[2] + vertices[3]) / 4.0;
  }
  // Shortest side, a scale for "near" when linking quads.
  [[nodiscard]] double shortest_side() const noexcept;
};

// One way of binarising the image: the detector tries several, because no single
// threshold survives blur, noise and uneven light in every photo.
struct QuadPass {
  int block_size = 0;  // adaptive-threshold block (odd, pixels); 0 = global Otsu
  int dilation = 0;    // 3x3 dilations of the light regions
};

// `equalized`: 8-bit single channel. `min_area`: smallest square, pixels^2.
std::vector<Quad> find_dark_quads(const cv::Mat& equalized, const QuadPass& pass, double min_area);

}  // namespace fabmark::calibration
