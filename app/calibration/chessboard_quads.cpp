// SPDX-License-Identifier: MIT
#include "app/calibration/chessboard_quads.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fabmark::calibration {
namespace {

// Diagonal checks: a chessboard square under perspective stays a convex
// quadrilateral whose diagonals are comparable; triangles with a kink and
// needles are blobs of glare or text. Sides are not checked: boards often have
// narrow squares along their edges.
bool plausible_square(const std::array<Eigen::Vector2d, 4>& v, double min_area) {
  double perimeter = 0;
  for (int k = 0; k < 4; ++k) perimeter += (v[(k + 1) % 4] - v[k]).norm();
  const double d1 = (v[2] - v[0]).norm(), d2 = (v[3] - v[1]).norm();
  double area = 0;
  for (int k = 0; k < 4; ++k) {
    const auto& a = v[k];
    const auto& b = v[(k + 1) % 4];
    area += a.x() * b.y() - b.x() * a.y();
  }
  area = std::abs(area) / 2;
  return area >= min_area && d1 >= 0.15 * perimeter && d2 >= 0.15 * perimeter && d1 * 4 > d2 && d2 * 4 > d1;
}

}  // namespace

double Quad::shortest_side() const noexcept {
  double s = 1e300;
  for (int k = 0; k < 4; ++k) s = std::min(s, (vertices[(k + 1) % 4] - vertices[k]).norm());
  return s;
}

std::vector<Quad> find_dark_quads(const cv::Mat& equalized, const QuadPass& pass, double min_area) {
  cv::Mat binary;
  if (pass.block_size > 0) {
    cv::adaptiveThreshold(equalized, binary, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY, pass.block_size, 0);
  } else {
    cv::threshold(equalized, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  }
  if (pass.dilation > 0) cv::dilate(binary, binary, cv::Mat(), cv::Point(-1, -1), pass.dilation);
  // Dark squares become the foreground. A light frame keeps squares cut by the
  // image border from merging with the outside.
  cv::Mat dark;
  cv::bitwise_not(binary, dark);
  cv::rectangle(dark, cv::Point(0, 0), cv::Point(dark.cols - 1, dark.rows - 1), cv::Scalar(0), 1);

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(dark, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);

  const double border = 2.0;
  std::vector<Quad> quads;
  std::vector<cv::Point> poly;
  for (const auto& contour : contours) {
    if (std::abs(cv::contourArea(contour)) < min_area) continue;
    // Simplify harder until four vertices remain (OpenCV's detector does the
    // same with tolerances of 1 to 7 pixels).
    bool four = false;
    for (int eps = 1; eps <= 7 && !four; ++eps) {
      cv::approxPolyDP(contour, poly, eps, true);
      four = poly.size() == 4;
    }
    if (!four || !cv::isContourConvex(poly)) continue;
    Quad q;
    bool near_border = false;
    for (int k = 0; k < 4; ++k) {
      q.vertices[k] = Eigen::Vector2d(poly[k].x, poly[k].y);
      near_border = near_border || poly[k].x < border || poly[k].y < border ||
                    poly[k].x > equalized.cols - 1 - border || poly[k].y > equalized.rows - 1 - border;
    }
    if (near_border || !plausible_square(q.vertices, min_area)) continue;
    double area2 = 0;
    for (int k = 0; k < 4; ++k) {
      const auto& a = q.vertices[k];
      const auto& b = q.vertices[(k + 1) % 4];
      area2 += a.x() * b.y() - b.x() * a.y();
    }
    if (area2 < 0) std::swap(q.vertices[1], q.vertices[3]);
    quads.push_back(q);
  }
  return quads;
}

}  // namespace fabmark::calibration
