// SPDX-License-Identifier: MIT
// Allocation-free stand-ins for the OpenCV imgproc calls the marker detector makes
// per frame (cv::resize INTER_AREA / INTER_LINEAR, cv::dilate / cv::erode with a
// rectangular kernel, cv::findContours RETR_TREE + CHAIN_APPROX_SIMPLE, cv::moments
// on a point contour, cv::cornerSubPix). OpenCV 4.6 allocates scratch inside
// most of these on every call (measured per call: resize INTER_AREA 4 on a
// fractional ratio, 0 on an integer one; dilate / erode 14; resize INTER_LINEAR
// 12; findContours 10; cornerSubPix 6; moments and compare 0). The real-time path
// may allocate nothing after start-up, so every buffer here is sized once, at
// construction, for the largest image.
//
// Each function states the OpenCV call it reproduces and how closely: the tests
// (tests/unit/fixed_imgproc) compare against OpenCV 4.6 and count allocations.
// All images are CV_8UC1 cv::Mat (views allowed); destinations must already have
// the right size and type: nothing here calls Mat::create.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

namespace fabmark::markers::fixed {

// --- 1. Resizing ------------------------------------------------------------------

// cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_AREA) for a downscale (dst no
// larger than src on either axis). Each output pixel is the mean of the source
// over its footprint [x * sx, (x + 1) * sx) x [y * sy, (y + 1) * sy), sx =
// src.cols / dst.cols, clipped to the image (a last, partial footprint is averaged
// over its clipped area), partial source pixels weighted by their overlap.
// Integer ratios (src = k * dst, the detector's full-frame case): the block sum
// times the float 1 / area, rounded half to even, except 2 x 2 blocks, rounded
// half up ((sum + 2) >> 2), as OpenCV does. Fractional ratios (an ROI that is not
// a multiple of the factor): float overlap weights (slivers up to 1e-3 px
// dropped), row sums then the column sum in float, as OpenCV rounds them.
// Bit-identical to OpenCV 4.6 in both cases (tested on integer and fractional
// ratios 2 to 5). Returns false (dst untouched) on a type or size mismatch.
bool resize_area(const cv::Mat& src, cv::Mat& dst);

// cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_LINEAR), up or down: bilinear,
// pixel-centre convention (dst pixel x samples src at (x + 0.5) * src.cols /
// dst.cols - 0.5). OpenCV's fixed point: 11-bit weights per axis, each rounded on
// its own; columns outside the image clamp the coordinate, rows clamp only the row
// index (both taps then read the edge row); the vertical pass reduces the
// horizontal sums by 4 bits, keeps the high 16 bits of each product and shifts by
// 2 with rounding; an exact halving is resize_area, as in OpenCV.
// Bit-identical to OpenCV 4.6 (upscales by 2, 3, 4, 8, a fractional ratio and
// halving tested). Returns false on a type mismatch or an empty image.
bool resize_linear(const cv::Mat& src, cv::Mat& dst);

// --- 2. Morphology ------------------------------------------------------------------

// Grey-level dilation / erosion by a full kw x kh rectangle anchored at its centre
// (kw / 2, kh / 2), one iteration, with replicated borders that look only inside
// the given view: cv::dilate / cv::erode(src, dst, cv::getStructuringElement(
// cv::MORPH_RECT, {kw, kh}), {-1, -1}, 1, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED).
// Bit-identical to OpenCV. A rectangle is separable (a column max, then a row
// max). The column pass costs three comparisons per pixel whatever the height, by
// van Herk's block prefix/suffix maxima (van Herk 1992; Gil & Werman 1993), done a
// whole row at a time; the row pass builds its window by doubling (log2 k + a few
// vector operations per pixel), which vectorises where van Herk's in-row prefix
// chain cannot.
// src and dst may be the same image.
class RectMorphology {
 public:
  RectMorphology(int max_width, int max_height, int kernel_width, int kernel_height);

  // Return false (dst untouched) if src is larger than the maximum, not CV_8UC1,
  // or dst does not match it.
  bool dilate(const cv::Mat& src, cv::Mat& dst);
  bool erode(const cv::Mat& src, cv::Mat& dst);

  [[nodiscard]] int kernel_width() const noexcept { return kw_; }
  [[nodiscard]] int kernel_height() const noexcept { return kh_; }

 private:
  template <typename Op>
  bool apply(const cv::Mat& src, cv::Mat& dst);
  template <typename Op>
  void columns(const cv::Mat& src, cv::Mat& dst, int k);
  template <typename Op>
  void row(const unsigned char* in, unsigned char* out, int w, int k);

  int max_w_, max_h_, kw_, kh_;
  cv::Mat vertical_;                 // the column pass, max_height x max_width
  cv::Mat pre_, suf_;                // van Herk block prefix / suffix extrema, padded rows
  std::vector<unsigned char> line_;  // one padded row for the row pass
};

// --- 3. Contours --------------------------------------------------------------------

// Contour area moments of a closed polygon (the points, last joined to first), by
// Green's theorem over its edges: cv::moments(points) for a std::vector<cv::Point>,
// all ten spatial moments and the derived central / normalised ones, bit-identical
// (as OpenCV, all signs are flipped when the signed area is negative, so m00 =
// |area|, and all moments are zero when |area| is at most FLT_EPSILON). cv::moments itself does not
// allocate for a point vector (see the test); this is for callers holding points in
// a ContourTracer's flat buffer.
cv::Moments contour_moments(std::span<const cv::Point> points) noexcept;

// cv::findContours(binary, contours, hierarchy, cv::RETR_TREE,
// cv::CHAIN_APPROX_SIMPLE, offset) into preallocated storage. Pixels != 0 are
// foreground; outside the image is background. Borders are followed as in Suzuki &
// Abe 1985 ("Topological structural analysis of digitized binary images by border
// following", algorithm 1): a raster scan starts an outer border at a 0 -> 1
// transition and a hole border at a >=1 -> 0 transition, follows it 8-connected,
// labels it with its sequence number NBD (negative where the pixel's right
// neighbour is a background pixel seen by the follower), and takes the parent from
// the last border met on the row (LNBD) by their table 1. The chain is reduced as
// CHAIN_APPROX_SIMPLE does: only the pixels where the step direction changes are
// kept, starting at the start pixel in following order (outer borders run
// counter-clockwise on screen, holes clockwise).
// Output order and hierarchy are OpenCV's: contours are listed depth first, a
// parent before its children, and siblings in reverse order of discovery;
// hierarchy[i] = [next sibling, previous sibling, first child, parent], -1 for none.
// Point-by-point and hierarchy identical to OpenCV (every border keeps its own
// label, so the Suzuki parents are exact).
// Capacity: at most max_contours contours and max_points points in all. On overflow
// the scan stops and truncated() is true; the contours found so far (a raster-order
// prefix, so every parent is present) are reported with a consistent hierarchy.
class ContourTracer {
 public:
  // Labels are 16-bit, so max_contours is capped at kMaxContours.
  static constexpr std::size_t kMaxContours = 32000;
  ContourTracer(int max_width, int max_height, std::size_t max_contours, std::size_t max_points);

  // Returns false (and no contours) if binary is not CV_8UC1 or is too large.
  bool trace(const cv::Mat& binary, cv::Point offset = {});

  [[nodiscard]] int size() const noexcept { return static_cast<int>(count_); }
  // Contour i (output order), offset applied; valid until the next trace().
  [[nodiscard]] std::span<const cv::Point> contour(int i) const noexcept;
  [[nodiscard]] std::span<const cv::Vec4i> hierarchy() const noexcept { return {hierarchy_.data(), count_}; }
  // The flat store: contour i is points()[offset(i), offset(i) + length(i)).
  [[nodiscard]] std::span<const cv::Point> points() const noexcept { return {points_.data(), used_points_}; }
  [[nodiscard]] std::size_t offset(int i) const noexcept;
  [[nodiscard]] std::size_t length(int i) const noexcept;
  [[nodiscard]] bool truncated() const noexcept { return truncated_; }

 private:
  struct Border {
    int parent = -1;  // discovery index, -1 for the frame
    bool hole = false;
    std::size_t start = 0, length = 0;  // in points_
    int first_child = -1, next = -1;    // tree links, discovery indices
    int out = -1;                       // output index
  };
  bool follow(int x, int y, bool hole, int nbd);
  void build_output(cv::Point offset);

  int max_w_, max_h_;
  using Label = std::int16_t;  // 0 background, 1 unvisited, +-NBD on borders
  std::vector<Label> labels_;  // (width + 2) x (height + 2): one background pixel of frame
  int stride_ = 0;
  std::vector<Border> borders_;
  std::vector<int> order_;  // output index -> discovery index
  std::vector<cv::Point> points_;
  std::vector<cv::Vec4i> hierarchy_;
  std::size_t count_ = 0, used_points_ = 0;
  bool truncated_ = false;
};

// --- 4. Sub-pixel corners -----------------------------------------------------------

// cv::cornerSubPix(image, corners, half_window, zero_zone, criteria) on CV_8UC1:
// Förstner's corner estimate iterated as OpenCV does. In a (2w+1) x (2h+1) window
// around the estimate q, sampled bilinearly (getRectSubPix convention, replicated
// edges), every gradient g_i at offset p_i should be orthogonal to p_i - q; the
// least-squares q solves (sum m_i g_i g_i^T) q = sum m_i g_i g_i^T p_i, weights m_i
// a separable Gaussian exp(-(d/w)^2) (zero inside the zero zone). Stops after
// criteria.maxCount iterations (COUNT) or when a step is below criteria.epsilon
// (EPS), if the system is singular, or if q leaves the image; a corner that ends more
// than the half window from its start is put back at the start. Samples, weights
// and sums are rounded as OpenCV rounds them, so a window inside the image gives
// OpenCV's result bit for bit (tested); a window crossing the image edge samples
// clamped coordinates, within 1e-3 px of OpenCV (which rounds that case
// differently).
class CornerRefiner {
 public:
  explicit CornerRefiner(int max_half_window);

  // Refines corners in place; false (corners untouched) if half_window exceeds the
  // maximum, the zero zone is not smaller than the window, or image is not CV_8UC1.
  bool refine(const cv::Mat& image, std::span<cv::Point2f> corners, cv::Size half_window, cv::Size zero_zone,
              const cv::TermCriteria& criteria);

 private:
  int max_half_;
  std::vector<float> mask_;    // (2w+1) x (2h+1) Gaussian weights
  std::vector<float> subpix_;  // (2w+3) x (2h+3) resampled window
  std::vector<float> wx_, wy_;
};

}  // namespace fabmark::markers::fixed
