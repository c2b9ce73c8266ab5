// SPDX-License-Identifier: MIT
#include "app/calibration/chessboard_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "app/calibration/chessboard_checks.hpp"
#include "app/calibration/chessboard_grid.hpp"
#include "app/calibration/chessboard_quads.hpp"

namespace fabmark::calibration {
namespace {

// Binarisations tried in turn. Blocks are fractions of the smaller image side
// (a block must span light and dark squares to find their mean); dilations of
// 0..3 pixels separate dark squares that touch at blurred corners.
std::vector<QuadPass> passes(const cv::Mat& img) {
  const int side = std::min(img.cols, img.rows);
  std::vector<QuadPass> out;
  for (int dilation = 0; dilation <= 3; ++dilation) {
    for (const double fraction : {0.2, 0.1}) {
      out.push_back({static_cast<int>(std::lround(side * fraction)) | 1, dilation});
    }
  }
  for (int dilation = 0; dilation <= 3; ++dilation) out.push_back({0, dilation});
  return out;
}

// Median distance between row and column neighbours: the square size in pixels.
double median_spacing(const std::vector<Eigen::Vector2d>& c, BoardSize size) {
  std::vector<double> d;
  for (int j = 0; j < size.rows; ++j) {
    for (int i = 0; i < size.columns; ++i) {
      const auto& p = c[j * size.columns + i];
      if (i + 1 < size.columns) d.push_back((c[j * size.columns + i + 1] - p).norm());
      if (j + 1 < size.rows) d.push_back((c[(j + 1) * size.columns + i] - p).norm());
    }
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// A refined grid is rejected if refinement jumped (a corner moved by a large
// part of a square) or the grid folds: every interior corner must lie near the
// midpoint of its two neighbours along both board axes (true under perspective
// and moderate lens distortion, false for a mislinked grid).
bool grid_is_regular(const std::vector<Eigen::Vector2d>& before, const std::vector<Eigen::Vector2d>& after,
                     BoardSize size, double spacing) {
  for (std::size_t k = 0; k < before.size(); ++k) {
    if ((after[k] - before[k]).norm() > 0.4 * spacing) return false;
  }
  const auto at = [&](int i, int j) { return after[j * size.columns + i]; };
  for (int j = 0; j < size.rows; ++j) {
    for (int i = 0; i < size.columns; ++i) {
      if (i > 0 && i + 1 < size.columns && ((at(i - 1, j) + at(i + 1, j)) / 2 - at(i, j)).norm() > 0.25 * spacing)
        return false;
      if (j > 0 && j + 1 < size.rows && ((at(i, j - 1) + at(i, j + 1)) / 2 - at(i, j)).norm() > 0.25 * spacing)
        return false;
    }
  }
  return true;
}

std::vector<cv::Point2f> to_cv(const std::vector<Eigen::Vector2d>& p) {
  std::vector<cv::Point2f> out;
  out.reserve(p.size());
  for (const auto& q : p) out.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  return out;
}

}  // namespace

Result<std::vector<Eigen::Vector2d>> find_chessboard(const cv::Mat& image, BoardSize size,
                                                     const DetectorOptions& options, const std::string& name) {
  if (size.columns < 2 || size.rows < 2) {
    return Status::error(ErrorCode::invalid_argument, "%s: board %dx%d: need at least 2x2 inner corners", name.c_str(),
                         size.columns, size.rows);
  }
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return Status::error(ErrorCode::invalid_argument, "%s: expected an 8-bit grey or colour image", name.c_str());
  }
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  // Histogram equalisation stretches dim or low-contrast photos before
  // thresholding; refinement below uses the untouched grey image.
  cv::Mat equalized;
  cv::equalizeHist(grey, equalized);
  // A square smaller than ~5x5 pixels carries no usable corner.
  const double min_area = 25.0;

  std::vector<LinkedGroup> groups;
  std::optional<std::vector<Eigen::Vector2d>> found;
  for (const QuadPass& pass : passes(equalized)) {
    const auto quads = find_dark_quads(equalized, pass, min_area);
    GridSearch grid = assemble_grid(quads, size);
    groups.insert(groups.end(), grid.groups.begin(), grid.groups.end());
    if (!grid.corners) continue;
    const double spacing = median_spacing(*grid.corners, size);
    std::vector<cv::Point2f> pts = to_cv(*grid.corners);
    // Two rounds, like OpenCV: a small window pulls the quad-vertex midpoints
    // onto the saddle, then the caller's window settles them. The window stays
    // below half a square so it never covers a neighbouring corner's saddle.
    cv::cornerSubPix(grey, pts, cv::Size(2, 2), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 15, 0.1));
    const int half = std::max(1, std::min(options.subpix_half_window, static_cast<int>(spacing * 0.5)));
    cv::cornerSubPix(grey, pts, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.subpix_iterations,
                                      options.subpix_epsilon));
    std::vector<Eigen::Vector2d> refined;
    refined.reserve(pts.size());
    for (const auto& p : pts) refined.emplace_back(p.x, p.y);
    if (!grid_is_regular(*grid.corners, refined, size, spacing)) continue;
    if (!filled_corners_are_plausible(grey, refined, grid.filled, size)) continue;
    found = std::move(refined);
    break;
  }
  if (found) {
    if (board_continues(grey, *found, size)) {
      return Status::error(ErrorCode::not_found,
                           "%s: no %dx%d chessboard found (a board with more corners: chessboard corners continue "
                           "beyond a %dx%d grid)",
                           name.c_str(), size.columns, size.rows, size.columns, size.rows);
    }
    return *found;
  }
  const LinkedGroup* largest = nullptr;
  for (const auto& g : groups) {
    if (!largest || g.corners > largest->corners) largest = &g;
  }
  if (largest) {
    return Status::error(ErrorCode::not_found,
                         "%s: no %dx%d chessboard found (the largest grid of linked squares had %dx%d inner corners)",
                         name.c_str(), size.columns, size.rows, largest->long_side, largest->short_side);
  }
  return Status::error(ErrorCode::not_found, "%s: no %dx%d chessboard found (no chessboard squares seen)", name.c_str(),
                       size.columns, size.rows);
}

}  // namespace fabmark::calibration
