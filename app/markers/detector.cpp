// SPDX-License-Identifier: MIT
#include "app/markers/detector.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "app/markers/marker_geometry.hpp"

namespace fabmark::markers {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

// Area and second moments of a closed contour (cv::moments reports them with
// m00 > 0 whatever the orientation, so holes and outer boundaries add up).
struct MarkerDetector::AreaMoments {
  double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0;
  void add(const cv::Moments& m) { m00 += m.m00, m10 += m.m10, m01 += m.m01, m20 += m.m20, m11 += m.m11, m02 += m.m02; }
  [[nodiscard]] cv::Point2d centroid() const { return {m10 / m00, m01 / m00}; }
  // Second central moments (the covariance of the region).
  [[nodiscard]] Eigen::Matrix2d covariance() const {
    const cv::Point2d c = centroid();
    Eigen::Matrix2d s;
    s << m20 / m00 - c.x * c.x, m11 / m00 - c.x * c.y, m11 / m00 - c.x * c.y, m02 / m00 - c.y * c.y;
    return s;
  }
  // Contour area over the area of the ellipse with the same second moments: 1 for
  // an ellipse (any affine image of the printed circle), less for other shapes.
  [[nodiscard]] double ellipse_fit() const {
    const cv::Point2d c = centroid();
    const double sxx = m20 / m00 - c.x * c.x, syy = m02 / m00 - c.y * c.y, sxy = m11 / m00 - c.x * c.y;
    const double det = sxx * syy - sxy * sxy;
    if (det <= 0) return 0;
    return m00 / (4 * std::numbers::pi * std::sqrt(det));
  }
};

namespace {

double bilinear(const cv::Mat& img, double x, double y) {
  x = std::clamp(x, 0.0, img.cols - 1.001);
  y = std::clamp(y, 0.0, img.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double wx = x - x0, wy = y - y0;
  const auto* r0 = img.ptr<unsigned char>(y0);
  const auto* r1 = img.ptr<unsigned char>(y0 + 1);
  return (r0[x0] * (1 - wx) + r0[x0 + 1] * wx) * (1 - wy) + (r1[x0] * (1 - wx) + r1[x0 + 1] * wx) * wy;
}

}  // namespace

namespace {
int decimation(const DetectorConfig& c) { return std::max(1, c.background_decimation); }
int low_res(int size, const DetectorConfig& c) { return (size + decimation(c) - 1) / decimation(c); }
// Closing removes dark structures narrower than the kernel: one marker and a margin.
int closing_kernel(const DetectorConfig& c) {
  return (static_cast<int>(std::ceil(c.max_diameter_px / decimation(c))) + 2) | 1;
}
}  // namespace

MarkerDetector::MarkerDetector(const DetectorConfig& config, int max_width, int max_height)
    : config_(config),
      morph_(low_res(max_width, config), low_res(max_height, config), closing_kernel(config), closing_kernel(config)),
      tracer_(low_res(max_width, config) * decimation(config), low_res(max_height, config) * decimation(config),
              fixed::ContourTracer::kMaxContours,
              static_cast<std::size_t>(low_res(max_width, config) * decimation(config)) *
                  static_cast<std::size_t>(low_res(max_height, config) * decimation(config))) {
  const int d = std::max(1, config_.background_decimation);
  config_.background_decimation = d;
  const int sw = (max_width + d - 1) / d, sh = (max_height + d - 1) / d;
  for (cv::Mat* m : {&small_, &small_scratch_, &small_background_, &small_minimum_, &small_threshold_})
    m->create(sh, sw, CV_8U);
  // Full-resolution buffers cover whole low-resolution pixels (up to d - 1 more).
  threshold_.create(sh * d, sw * d, CV_8U);
  binary_.create(sh * d, sw * d, CV_8U);
  corner_.resize(1);
  detections_.reserve(static_cast<std::size_t>(config_.max_detections));
}

std::span<const MarkerDetection> MarkerDetector::detect(const cv::Mat& image) {
  timings_ = {};
  counts_ = {};
  detections_.clear();
  detect_region(image, cv::Rect(0, 0, image.cols, image.rows));
  return detections_;
}

std::span<const MarkerDetection> MarkerDetector::detect_in(const cv::Mat& image, std::span<const cv::Rect> regions) {
  timings_ = {};
  counts_ = {};
  detections_.clear();
  const cv::Rect frame(0, 0, image.cols, image.rows);
  for (const auto& r : regions) {
    const cv::Rect clipped = r & frame;
    if (clipped.width < config_.min_diameter_px || clipped.height < config_.min_diameter_px) continue;
    detect_region(image, clipped);
  }
  return detections_;
}

void MarkerDetector::detect_region(const cv::Mat& image, const cv::Rect& region) {
  const cv::Mat roi = image(region);
  auto t0 = Clock::now();
  // A window a few rings across (tracking) is lit evenly enough for one threshold:
  // its brightest and darkest pixels stand for the background and the ring.
  flat_ = region.area() <= config_.flat_window_px * config_.flat_window_px;
  cv::Rect lit(0, 0, region.width, region.height);
  if (flat_) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(roi, &lo, &hi);
    flat_background_ = hi;
    const double top_hat = std::max({config_.depth_fraction * (hi - lo), config_.min_contrast * hi,
                                     static_cast<double>(config_.min_tophat_levels)});
    timings_.background += ms_since(t0);
    if (hi - lo < 2 * config_.min_tophat_levels) return;
    t0 = Clock::now();
    cv::compare(roi, cv::Scalar(hi - top_hat), binary_(lit), cv::CMP_LT);
  } else {
    lit = background_stage(roi);
    timings_.background += ms_since(t0);
    if (lit.empty()) return;
    t0 = Clock::now();
    binarise_stage(roi, lit);
  }
  timings_.binarise += ms_since(t0);
  t0 = Clock::now();
  contour_stage(region, lit);
  timings_.contours += ms_since(t0);
  t0 = Clock::now();
  ring_stage(image, region);
  timings_.rings += ms_since(t0);
}

cv::Rect MarkerDetector::background_stage(const cv::Mat& roi) {
  const int d = config_.background_decimation;
  const cv::Size small_size((roi.cols + d - 1) / d, (roi.rows + d - 1) / d);
  const cv::Rect whole({0, 0}, small_size);
  // Bilinear decimation reads 2 x 2 of every 4 x 4 block, several times cheaper
  // than area averaging: the closing needs only the lit level, and the checker's
  // dark quadrants, wider than a block, keep the local minimum honest.
  cv::Mat small_whole = small_(whole);
  fixed::resize_linear(roi, small_whole);
  const int levels = config_.min_tophat_levels;
  // The lit object: pixels brighter than the far wall, grown by the kernel so the
  // morphology below sees all it needs; the rest of the frame is skipped.
  cv::compare(small_(whole), cv::Scalar(2 * levels), small_scratch_(whole), cv::CMP_GT);
  const cv::Rect bright = cv::boundingRect(small_scratch_(whole));
  if (bright.empty()) return {};
  const int k = morph_.kernel_width();
  const cv::Rect s = cv::Rect(bright.x - k, bright.y - k, bright.width + 2 * k, bright.height + 2 * k) & whole;
  cv::Mat small = small_(s), scratch = small_scratch_(s), background = small_background_(s),
          minimum = small_minimum_(s), threshold = small_threshold_(s);
  // Replicated borders inside each view (BORDER_ISOLATED): the views are windows of
  // frame-sized buffers whose other pixels are stale.
  morph_.dilate(small, scratch);
  morph_.erode(scratch, background);  // closing
  // The local minimum (the darkest, area-averaged ring nearby) sets the threshold.
  morph_.erode(small, minimum);
  // dark  <=>  background - image > max(depth_fraction * (background - minimum),
  //                                     min_contrast * background, min_tophat_levels)
  const double f = config_.depth_fraction, c = config_.min_contrast;
  // Outside the cropped part the threshold is 0: nothing there is dark.
  // (Row by row: cv::Mat::setTo allocates for its scalar on every call.)
  for (int y = 0; y < whole.height; ++y)
    std::memset(small_threshold_.ptr<unsigned char>(y), 0, static_cast<std::size_t>(whole.width));
  int x0 = s.width, y0 = s.height, x1 = -1, y1 = -1;
  for (int y = 0; y < s.height; ++y) {
    const auto* bg = background.ptr<unsigned char>(y);
    const auto* mn = minimum.ptr<unsigned char>(y);
    auto* t = threshold.ptr<unsigned char>(y);
    for (int x = 0; x < s.width; ++x) {
      const double b = bg[x];
      const double top_hat = std::max({f * (b - mn[x]), c * b, static_cast<double>(levels)});
      t[x] = static_cast<unsigned char>(std::max(0.0, b - top_hat));
      if (bg[x] > 2 * levels) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return {};
  // One low-resolution pixel of margin: the upsampled threshold ramps over it.
  x0 = std::max(0, s.x + x0 - 1), y0 = std::max(0, s.y + y0 - 1);
  x1 = std::min(small_size.width - 1, s.x + x1 + 1), y1 = std::min(small_size.height - 1, s.y + y1 + 1);
  return cv::Rect(x0 * d, y0 * d, (x1 - x0 + 1) * d, (y1 - y0 + 1) * d) & cv::Rect(0, 0, roi.cols, roi.rows);
}

void MarkerDetector::binarise_stage(const cv::Mat& roi, const cv::Rect& lit) {
  const int d = config_.background_decimation;
  const int sx0 = lit.x / d, sy0 = lit.y / d;
  const int sx1 = (lit.x + lit.width + d - 1) / d, sy1 = (lit.y + lit.height + d - 1) / d;
  const cv::Rect s(sx0, sy0, sx1 - sx0, sy1 - sy0);
  cv::Mat full = threshold_(cv::Rect(0, 0, s.width * d, s.height * d));
  fixed::resize_linear(small_threshold_(s), full);
  const cv::Rect r({0, 0}, lit.size());
  cv::compare(roi(lit), full(r), binary_(r), cv::CMP_LT);
}

void MarkerDetector::contour_stage(const cv::Rect& region, const cv::Rect& lit) {
  tracer_.trace(binary_(cv::Rect({0, 0}, lit.size())), region.tl() + lit.tl());
}

double MarkerDetector::background_at(const cv::Rect& region, double x, double y) const {
  if (flat_) return flat_background_;
  const int d = config_.background_decimation;
  const int sw = (region.width + d - 1) / d, sh = (region.height + d - 1) / d;
  const int sx = std::clamp(static_cast<int>(x - region.x) / d, 0, sw - 1);
  const int sy = std::clamp(static_cast<int>(y - region.y) / d, 0, sh - 1);
  return small_background_.at<unsigned char>(sy, sx);
}

void MarkerDetector::ring_stage(const cv::Mat& image, const cv::Rect& region) {
  const int n = tracer_.size();
  const auto hierarchy = tracer_.hierarchy();
  counts_.contours += n;
  const double min_area = std::numbers::pi * 0.25 * config_.min_diameter_px * config_.min_diameter_px;
  const double max_area = std::numbers::pi * 0.25 * config_.max_diameter_px * config_.max_diameter_px;
  const double hole_scale = kRingInner / kRingOuter;  // hole diameter / ring diameter as drawn
  for (int i = 0; i < n; ++i) {
    const cv::Vec4i& h = hierarchy[static_cast<std::size_t>(i)];
    if (h[2] < 0) continue;  // no hole: not a ring
    int depth = 0;
    for (int p = h[3]; p >= 0; p = hierarchy[static_cast<std::size_t>(p)][3]) ++depth;
    if (depth % 2 != 0) continue;  // a hole's boundary, not a dark component's
    const auto outer_contour = tracer_.contour(i);
    if (outer_contour.size() < 4) continue;
    ++counts_.with_hole;
    AreaMoments outer;
    outer.add(fixed::contour_moments(outer_contour));
    // The hole: every sizeable child. Blur can bridge the gap between the checker's
    // dark quadrants and the ring, splitting the hole in two; their union is the hole.
    AreaMoments hole;
    for (int c = h[2]; c >= 0; c = hierarchy[static_cast<std::size_t>(c)][0]) {
      const cv::Moments m = fixed::contour_moments(tracer_.contour(c));
      if (m.m00 > 0.03 * outer.m00) hole.add(m);
    }
    const double ratio = hole.m00 / outer.m00;
    const bool ring = outer.m00 >= min_area && outer.m00 <= max_area &&
                      outer.ellipse_fit() >= config_.min_ellipse_fit && hole.m00 > 0 &&
                      ratio >= config_.min_hole_ratio && ratio <= config_.max_hole_ratio &&
                      (outer.centroid() - hole.centroid()).dot(outer.centroid() - hole.centroid()) <=
                          std::pow(config_.max_centre_offset * 2 * std::sqrt(outer.m00 / std::numbers::pi), 2);
    if (ring) {
      try_marker(image, region, hole, 2 * std::sqrt(outer.m00 / std::numbers::pi), outer.ellipse_fit());
      continue;
    }
    // Not a clean ring: a ring merged with a dark neighbour (the self-shadow's
    // edge, the silhouette against the dark wall) still encloses its hole alone.
    // Each elliptical child is a candidate marker interior; the corner test decides.
    ++counts_.shape;
    const std::size_t before = detections_.size();
    const double union_diameter = 2 * std::sqrt(hole.m00 / std::numbers::pi) / hole_scale;
    if (hole.m00 > 0 && union_diameter >= config_.min_diameter_px && union_diameter <= config_.max_diameter_px &&
        hole.ellipse_fit() >= config_.min_ellipse_fit) {
      try_marker(image, region, hole, union_diameter, hole.ellipse_fit());  // a split hole, whole again
    }
    if (detections_.size() > before) continue;
    for (int c = h[2]; c >= 0; c = hierarchy[static_cast<std::size_t>(c)][0]) {
      AreaMoments one;
      one.add(fixed::contour_moments(tracer_.contour(c)));
      const double d = 2 * std::sqrt(one.m00 / std::numbers::pi) / hole_scale;
      if (d < config_.min_diameter_px || d > config_.max_diameter_px) continue;
      if (one.ellipse_fit() < config_.min_ellipse_fit) continue;
      try_marker(image, region, one, d, one.ellipse_fit());
    }
  }
}

void MarkerDetector::try_marker(const cv::Mat& image, const cv::Rect& region, const AreaMoments& hole, double diameter,
                                double shape_quality) {
  // A uniform ellipse's boundary lies at twice the square root of its covariance:
  // this maps the unit circle onto the hole as imaged (tilt included).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(hole.covariance());
  if (eig.eigenvalues().minCoeff() <= 0) {
    ++counts_.hole;
    return;
  }
  const Eigen::Matrix2d hole_shape =
      2 * eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  const cv::Point2d ch = hole.centroid();
  const double bg = background_at(region, ch.x, ch.y);
  MarkerDetection det;
  det.diameter_px = diameter;
  const auto t0 = Clock::now();
  const bool ok = refine_corner(image, ch, hole_shape, bg, det);
  timings_.corners += ms_since(t0);
  if (!ok) {
    ++counts_.corner;
    return;
  }
  ++counts_.accepted;
  det.quality *= std::min(1.0, shape_quality);
  bool duplicate = false;  // overlapping tracking regions see the same ring twice
  for (const auto& d : detections_) duplicate = duplicate || (d.centre - det.centre).norm() < 0.25 * diameter;
  if (!duplicate && detections_.size() < detections_.capacity()) detections_.push_back(det);
}

void MarkerDetector::refine_at(const cv::Mat& image, std::span<const CornerGuess> guesses,
                               std::span<MarkerDetection> out, std::span<char> found) {
  const auto t0 = Clock::now();
  timings_ = {};
  counts_ = {};
  for (std::size_t i = 0; i < guesses.size() && i < out.size() && i < found.size(); ++i) {
    const CornerGuess& g = guesses[i];
    found[i] = 0;
    const int x = static_cast<int>(g.centre.x()), y = static_cast<int>(g.centre.y());
    const double reach = g.shape.norm();  // ~ s in pixels
    if (x < 2 || y < 2 || x >= image.cols - 2 || y >= image.rows - 2 || !(reach > 1)) continue;
    double bg = g.background;
    if (bg <= 0) {
      // The paper's brightness just outside the ring: the brightest of 8 samples.
      for (int k = 0; k < 8; ++k) {
        const double th = k * std::numbers::pi / 4;
        const Eigen::Vector2d p = g.centre + g.shape * (0.6 * Eigen::Vector2d(std::cos(th), std::sin(th)));
        bg = std::max(bg, bilinear(image, p.x(), p.y()));
      }
    }
    MarkerDetection det;
    det.diameter_px = 2 * kRingOuter * std::sqrt(std::abs(g.shape.determinant()));
    if (refine_corner(image, cv::Point2d(g.centre.x(), g.centre.y()), g.shape * kRingInner, bg, det)) {
      out[i] = det;
      found[i] = 1;
      ++counts_.accepted;
    } else {
      ++counts_.corner;
    }
  }
  timings_.corners = ms_since(t0);
}

// The corner as the point every image gradient in the window is orthogonal to:
// p = (sum w g g^T)^-1 sum w g g^T q over window pixels q (Forstner and Gulch
// 1987; what cv::cornerSubPix solves), Gaussian weights of sigma = window / 2,
// iterated from the guess. Central differences on bilinear samples; no allocation.
bool MarkerDetector::gradient_corner(const cv::Mat& image, int win, double& cx, double& cy) const {
  const double inv2s2 = 1.0 / (2.0 * (0.5 * win) * (0.5 * win));
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (int dy = -win; dy <= win; ++dy) {
      for (int dx = -win; dx <= win; ++dx) {
        const double qx = cx + dx, qy = cy + dy;
        const double gx = 0.5 * (bilinear(image, qx + 1, qy) - bilinear(image, qx - 1, qy));
        const double gy = 0.5 * (bilinear(image, qx, qy + 1) - bilinear(image, qx, qy - 1));
        const double w = std::exp(-(dx * dx + dy * dy) * inv2s2);
        const double gxx = w * gx * gx, gxy = w * gx * gy, gyy = w * gy * gy;
        A(0, 0) += gxx, A(0, 1) += gxy, A(1, 1) += gyy;
        b.x() += gxx * qx + gxy * qy;
        b.y() += gxy * qx + gyy * qy;
      }
    }
    A(1, 0) = A(0, 1);
    const double det = A.determinant();
    if (!(det > 1e-12 * A.squaredNorm())) return false;  // an edge or flat: no corner
    const Eigen::Vector2d p = A.inverse() * b;
    const double step = std::hypot(p.x() - cx, p.y() - cy);
    cx = p.x(), cy = p.y();
    if (!std::isfinite(cx) || !std::isfinite(cy) || step > 2.0 * win) return false;
    if (step < 1e-3) break;
  }
  return true;
}

bool MarkerDetector::refine_corner(const cv::Mat& image, const cv::Point2d& guess, const Eigen::Matrix2d& hole_shape,
                                   double background, MarkerDetection& out) {
  // hole_shape maps the unit circle onto the imaged hole (radius kRingInner).
  const Eigen::Matrix2d to_image = hole_shape / kRingInner;  // marker units (of s) -> px offsets
  // Harmonic mean of the semi-axes 2ab / (a + b): near the minor one when tilted.
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(hole_shape);
  const double sa = svd.singularValues()(0), sb = svd.singularValues()(1);
  const double minor = 2 * sa * sb / std::max(1e-9, sa + sb);
  const double checker_minor = minor * (kCheckerRadius / kRingInner);
  // The window stays inside the checker disk: the gap and ring edges would pull
  // the gradient-orthogonality solution off the corner.
  const int win = std::max(2, static_cast<int>(std::lround(config_.corner_window * checker_minor)));
  double cx = guess.x, cy = guess.y;
  if (config_.use_opencv_corner_subpix) {
    corner_[0] = cv::Point2f(static_cast<float>(guess.x), static_cast<float>(guess.y));
    cv::cornerSubPix(image, corner_, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
    cx = corner_[0].x, cy = corner_[0].y;
  } else if (!gradient_corner(image, win, cx, cy)) {
    return false;
  }
  if (std::hypot(cx - guess.x, cy - guess.y) > 0.5 * minor) return false;

  // Circular profile around the corner, on the marker (the ellipse the circle of
  // radius 0.6 kCheckerRadius images to): a checker gives a square wave of period
  // pi, whose second harmonic has amplitude (2/pi)(light - dark).
  constexpr int kSamples = 16;
  const double rho = 0.6 * kCheckerRadius;
  const double ring_rho = 0.5 * (kRingInner + kRingOuter);
  double re = 0, im = 0, ring = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double th = 2 * std::numbers::pi * k / kSamples;
    const Eigen::Vector2d u(std::cos(th), std::sin(th));
    const Eigen::Vector2d p = to_image * (rho * u), q = to_image * (ring_rho * u);
    const double v = bilinear(image, cx + p.x(), cy + p.y());
    re += v * std::cos(2 * th);
    im += v * std::sin(2 * th);
    ring += bilinear(image, cx + q.x(), cy + q.y());
  }
  ring /= kSamples;
  const double second_harmonic = 2.0 * std::hypot(re, im) / kSamples;
  const double depth = background - ring;
  if (depth <= config_.min_tophat_levels) return false;
  const double score = second_harmonic / ((2 / std::numbers::pi) * depth);
  if (score < config_.min_corner_score) return false;
  out.centre = {cx, cy};
  out.quality = std::min(1.0, score);
  return true;
}

}  // namespace fabmark::markers
