// SPDX-License-Identifier: MIT
// The marker detector (paper section 3.3, first paragraph), as a short pipeline of
// named stages in the manner of AprilTag 3, each with its tunable and its timing:
//
//   background  black top-hat: the local background is the image's morphological
//               closing (computed at 1/decimation resolution: closing removes dark
//               structures smaller than the kernel, so the kernel only has to be
//               larger than the largest marker); top-hat = background - image.
//               The per-pixel threshold is formed at that resolution too, and the
//               later stages run only inside the bounding box of the lit object
//               (background above 2 x min_tophat_levels): the far wall is skipped
//   binarise    a pixel is dark when its top-hat exceeds `depth_fraction` of the
//               local marker depth (background - local minimum, the minimum from
//               an erosion at the same low resolution), and at least
//               `min_contrast` of the local background and `min_tophat_levels`:
//               uneven IR illumination cancels in the ratios, and the threshold
//               follows the marker's own contrast, which covering and smoothing
//               lower by different amounts
//   contours    cv::findContours, RETR_TREE: the ring is an outer contour whose
//               holes (children) have the ring's area ratio (kRingInner/kRingOuter)^2
//   rings       shape tests on both contours' moments reject blobs that are not
//               rings (size, ellipse fit, concentricity, area ratio); a dark
//               component that fails them (a ring merged with the self-shadow's
//               edge or the silhouette) offers each elliptical hole instead
//   corners     the checker corner inside the hole, refined by gradient
//               orthogonality (cv::cornerSubPix's equations, solved here without
//               allocating; cv::cornerSubPix itself on request) with a window
//               scaled to the checker's apparent radius, then scored by the
//               second circular harmonic of the image around it (a checker corner is
//               the only pattern with a strong period-pi profile)
//
// Tracking windows (up to flat_window_px square) skip the low-resolution stages:
// one threshold from the window's brightest and darkest pixels, the same rule.
//
// Buffers live in the detector and are sized at construction for the largest
// frame; after the first frame the stages reuse them and allocate nothing
// (morphology, resizing and contours run on fixed_imgproc.hpp).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/markers/fixed_imgproc.hpp"

namespace fabmark::markers {

struct DetectorConfig {
  double min_diameter_px = 9;     // smallest ring (outer diameter) worth detecting
  double max_diameter_px = 90;    // sets the closing kernel: larger dark blobs are background
  int background_decimation = 4;  // closing at 1/4 resolution: 16x fewer pixels
  double depth_fraction = 0.4;    // of background - local minimum: mid-grey between ring and paper
  double min_contrast = 0.10;     // top-hat / background for a dark pixel, at least
  int min_tophat_levels = 6;      // and at least this many grey levels (dark wall, noise)
  double min_hole_ratio = 0.25;   // hole area / outer area; the drawn ring gives 0.58
  double max_hole_ratio = 0.92;
  double min_ellipse_fit = 0.80;    // contour area / area of its moment ellipse
  double max_centre_offset = 0.12;  // hole centroid vs outer centroid, of the diameter
  double min_corner_score = 0.30;   // second harmonic / what an ideal checker gives
  double corner_window = 0.55;      // cornerSubPix half window, of the checker radius
  int max_detections = 96;
  // cv::cornerSubPix allocates scratch per call; the detector's own solver of
  // the same equations does not (the real-time default).
  bool use_opencv_corner_subpix = false;
  int flat_window_px = 128;  // regions up to this square use one threshold (tracking)
};

struct MarkerDetection {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // the checker corner, px
  double diameter_px = 0;                            // ring outer diameter (area-equivalent)
  double quality = 0;                                // 0..1: ring shape x corner strength
};

struct DetectorTimings {  // milliseconds, last call
  double background = 0, binarise = 0, contours = 0, rings = 0, corners = 0;
  [[nodiscard]] double total() const noexcept { return background + binarise + contours + rings + corners; }
};

// Why candidates were dropped, last call: the tuning record of every stage.
struct DetectorCounts {
  int contours = 0, with_hole = 0, size = 0, shape = 0, hole = 0, offset = 0, corner = 0, accepted = 0;
};

class MarkerDetector {
 public:
  MarkerDetector(const DetectorConfig& config, int max_width, int max_height);

  // Detections in a CV_8UC1 image; the span stays valid until the next call.
  std::span<const MarkerDetection> detect(const cv::Mat& image);
  // The same, restricted to regions (tracking: around predicted markers). Regions
  // are clipped to the image; a marker is reported once even if regions overlap.
  std::span<const MarkerDetection> detect_in(const cv::Mat& image, std::span<const cv::Rect> regions);

  // The corners stage alone, at predicted markers (tracking fast path): each guess
  // is refined by cornerSubPix and kept only if the checker test passes there.
  // `shape` maps marker-plane units (of s) to pixel offsets at the centre (the
  // projection's Jacobian times [tangent bitangent] s). Results are in guess
  // order; `found[i]` tells whether guess i was confirmed.
  struct CornerGuess {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    Eigen::Matrix2d shape = Eigen::Matrix2d::Identity();
    double background = 0;  // 0: estimate from the neighbourhood
  };
  void refine_at(const cv::Mat& image, std::span<const CornerGuess> guesses, std::span<MarkerDetection> out,
                 std::span<char> found);

  [[nodiscard]] const DetectorConfig& config() const noexcept { return config_; }
  [[nodiscard]] const DetectorTimings& timings() const noexcept { return timings_; }
  [[nodiscard]] const DetectorCounts& counts() const noexcept { return counts_; }

 private:
  void detect_region(const cv::Mat& image, const cv::Rect& region);
  // Returns the lit part of the region (region coordinates), possibly empty.
  cv::Rect background_stage(const cv::Mat& roi);
  void binarise_stage(const cv::Mat& roi, const cv::Rect& lit);
  void contour_stage(const cv::Rect& region, const cv::Rect& lit);
  [[nodiscard]] double background_at(const cv::Rect& region, double x, double y) const;
  void ring_stage(const cv::Mat& image, const cv::Rect& region);
  struct AreaMoments;
  void try_marker(const cv::Mat& image, const cv::Rect& region, const AreaMoments& hole, double diameter,
                  double shape_quality);
  bool gradient_corner(const cv::Mat& image, int win, double& cx, double& cy) const;
  bool refine_corner(const cv::Mat& image, const cv::Point2d& guess, const Eigen::Matrix2d& hole_shape,
                     double background, MarkerDetection& out);

  DetectorConfig config_;
  DetectorTimings timings_;
  DetectorCounts counts_;
  bool flat_ = false;  // this region is binarised with one threshold
  double flat_background_ = 0;
  cv::Mat small_, small_scratch_, small_background_, small_minimum_, small_threshold_;  // 1/decimation
  cv::Mat threshold_, binary_;                                                          // full resolution
  // Allocation-free stand-ins for cv::dilate/erode and cv::findContours, which
  // allocate on every call (fixed_imgproc.hpp; bit-identical results).
  fixed::RectMorphology morph_;
  fixed::ContourTracer tracer_;
  std::vector<cv::Point2f> corner_;
  std::vector<MarkerDetection> detections_;
};

}  // namespace fabmark::markers
