// SPDX-License-Identifier: MIT
// The allocation-free imgproc stand-ins against the OpenCV calls they replace, on
// random images and on rendered marker-like images (rings around checker corners,
// blurred, unevenly lit, noisy), and their allocation counts after the first call.
#include "app/markers/fixed_imgproc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "platform/allocation_counter.hpp"

namespace fabmark::markers::fixed {
namespace {

cv::Mat random_image(int w, int h, std::uint64_t seed) {
  cv::Mat m(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Bright paper under a lateral light ramp, dark rings (outer radius r, hole 0.76 r)
// around a two-quadrant checker, blurred like a defocused lens, with sensor noise.
cv::Mat marker_image(int w, int h, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat m(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(150 + 80.0 * x / w);
  const int n = 6 + static_cast<int>(rng.uniform(0, 6));
  for (int k = 0; k < n; ++k) {
    const double r = rng.uniform(6.0, 40.0);
    const cv::Point c(static_cast<int>(rng.uniform(r + 2, w - r - 2)), static_cast<int>(rng.uniform(r + 2, h - r - 2)));
    const int shift = 4;  // sub-pixel drawing
    const cv::Point cs(c.x << shift, c.y << shift);
    cv::circle(m, cs, static_cast<int>(r * (1 << shift)), cv::Scalar(30), cv::FILLED, cv::LINE_AA, shift);
    cv::circle(m, cs, static_cast<int>(0.76 * r * (1 << shift)), cv::Scalar(210), cv::FILLED, cv::LINE_AA, shift);
    const int q = static_cast<int>(0.5 * r);
    cv::rectangle(m, cv::Rect(c.x - q, c.y - q, q, q), cv::Scalar(40), cv::FILLED);
    cv::rectangle(m, cv::Rect(c.x, c.y, q, q), cv::Scalar(40), cv::FILLED);
  }
  cv::GaussianBlur(m, m, cv::Size(5, 5), 1.2);
  cv::Mat noise(h, w, CV_16S);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  cv::Mat m16;
  m.convertTo(m16, CV_16S);
  m16 += noise;
  m16.convertTo(m, CV_8U);
  return m;
}

int max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  double v = 0;
  cv::minMaxLoc(cv::abs(a - b), nullptr, &v);
  return static_cast<int>(v);
}

// --- resize -----------------------------------------------------------------------

TEST(FixedResizeArea, IntegerRatiosBitIdenticalToOpenCV) {
  for (int k : {2, 3, 4, 5}) {
    for (int seed = 0; seed < 4; ++seed) {
      const cv::Mat src = seed % 2 ? random_image(80 * k, 64 * k, seed) : marker_image(80 * k, 64 * k, seed);
      cv::Mat ref, out(64, 80, CV_8U);
      cv::resize(src, ref, out.size(), 0, 0, cv::INTER_AREA);
      ASSERT_TRUE(resize_area(src, out));
      EXPECT_EQ(cv::countNonZero(ref != out), 0) << "k " << k << " seed " << seed;
    }
  }
}

TEST(FixedResizeArea, NonSquareIntegerRatiosBitIdenticalToOpenCV) {
  for (cv::Size k : {cv::Size(4, 1), cv::Size(1, 4), cv::Size(2, 1), cv::Size(3, 2), cv::Size(2, 4), cv::Size(1, 1)}) {
    const cv::Mat src = random_image(60 * k.width, 40 * k.height, 31);
    cv::Mat ref, out(40, 60, CV_8U);
    cv::resize(src, ref, out.size(), 0, 0, cv::INTER_AREA);
    ASSERT_TRUE(resize_area(src, out));
    EXPECT_EQ(cv::countNonZero(ref != out), 0) << k;
  }
}

TEST(FixedResizeArea, BlocksWiderThanTheWorkingChunk) {
  for (auto [src_size, dst_size] :
       {std::pair{cv::Size(2100, 3), cv::Size(1, 1)}, {cv::Size(1500, 2), cv::Size(2, 1)}}) {
    const cv::Mat src = random_image(src_size.width, src_size.height, 5);
    cv::Mat ref, out(dst_size, CV_8U);
    cv::resize(src, ref, dst_size, 0, 0, cv::INTER_AREA);
    ASSERT_TRUE(resize_area(src, out));
    EXPECT_EQ(cv::countNonZero(ref != out), 0) << src_size;
  }
}

TEST(FixedResizeArea, FractionalRatiosBitIdenticalToOpenCV) {
  // The detector's ROI path: ceil(size / d) output pixels for a size not a multiple of d.
  int differing = 0;
  for (int d : {2, 3, 4, 5}) {
    for (int seed = 0; seed < 8; ++seed) {
      const int w = 301 + 3 * seed, h = 203 + 5 * seed;
      const cv::Mat src = seed % 2 ? random_image(w, h, seed) : marker_image(w, h, seed);
      cv::Mat ref, out((h + d - 1) / d, (w + d - 1) / d, CV_8U);
      cv::resize(src, ref, out.size(), 0, 0, cv::INTER_AREA);
      ASSERT_TRUE(resize_area(src, out));
      EXPECT_LE(max_abs_diff(ref, out), 1) << w << "x" << h << " / " << d;
      differing += cv::countNonZero(ref != out);
    }
  }
  EXPECT_EQ(differing, 0);
}

TEST(FixedResizeLinear, UpscaleBitIdenticalToOpenCV) {
  for (int k : {2, 3, 4, 8}) {
    for (int seed = 0; seed < 4; ++seed) {
      const cv::Mat src = seed % 2 ? random_image(81, 63, seed) : marker_image(81, 63, seed);
      cv::Mat ref, out(63 * k, 81 * k, CV_8U);
      cv::resize(src, ref, out.size(), 0, 0, cv::INTER_LINEAR);
      ASSERT_TRUE(resize_linear(src, out));
      EXPECT_EQ(cv::countNonZero(ref != out), 0) << "k " << k << " seed " << seed;
    }
  }
  // A view into a larger buffer, as the detector's threshold window.
  cv::Mat big = random_image(200, 200, 9), small = random_image(40, 30, 10);
  cv::Mat ref, view = big(cv::Rect(0, 0, 160, 120));
  cv::resize(small, ref, view.size(), 0, 0, cv::INTER_LINEAR);
  ASSERT_TRUE(resize_linear(small, view));
  EXPECT_EQ(cv::countNonZero(ref != view), 0);
  // Halving and a fractional downscale (not used by the detector).
  for (cv::Size d : {cv::Size(20, 15), cv::Size(17, 11)}) {
    cv::Mat half(d, CV_8U), ref_half;
    cv::resize(small, ref_half, d, 0, 0, cv::INTER_LINEAR);
    ASSERT_TRUE(resize_linear(small, half));
    EXPECT_EQ(cv::countNonZero(ref_half != half), 0) << d;
  }
  // Fractional ratios (not used by the detector): within one level.
  cv::Mat odd(97, 131, CV_8U), ref_odd;
  cv::resize(small, ref_odd, odd.size(), 0, 0, cv::INTER_LINEAR);
  ASSERT_TRUE(resize_linear(small, odd));
  EXPECT_LE(max_abs_diff(ref_odd, odd), 1);
  std::cout << "[ info ] linear 40x30 -> 131x97: " << cv::countNonZero(ref_odd != odd) << " of " << odd.total()
            << " differ\n";
}

TEST(FixedResize, NoAllocationsAfterTheFirstCall) {
  const cv::Mat src = marker_image(1280, 1024, 3);
  cv::Mat small(256, 320, CV_8U), big(1024, 1280, CV_8U), frac(241, 301, CV_8U);
  const cv::Mat roi = src(cv::Rect(3, 5, 1201, 962));
  resize_area(src, small);
  resize_linear(small, big);
  resize_area(roi, frac);
  AllocationCounter::start();
  for (int i = 0; i < 100; ++i) {
    resize_area(src, small);
    resize_linear(small, big);
    resize_area(roi, frac);
  }
  EXPECT_EQ(AllocationCounter::stop(), 0u);
}

// --- morphology -------------------------------------------------------------------

TEST(FixedMorphology, RectangleBitIdenticalToOpenCV) {
  constexpr int kBorder = cv::BORDER_REPLICATE | cv::BORDER_ISOLATED;
  // 25 x 25 is the detector's kernel (max diameter 90 px at 1/4 resolution).
  for (cv::Size k : {cv::Size(25, 25), cv::Size(3, 3), cv::Size(1, 5), cv::Size(8, 5), cv::Size(41, 41)}) {
    RectMorphology morph(330, 270, k.width, k.height);
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, k);
    for (int seed = 0; seed < 4; ++seed) {
      // A view into a larger buffer with garbage around it: ISOLATED must ignore it.
      cv::Mat big = random_image(330, 270, 100 + seed);
      const cv::Mat src = seed % 2 ? big(cv::Rect(7, 5, 301, 243)) : marker_image(320, 256, seed);
      cv::Mat ref_d, ref_e, out_d(src.size(), CV_8U), out_e(src.size(), CV_8U);
      cv::dilate(src, ref_d, kernel, cv::Point(-1, -1), 1, kBorder);
      cv::erode(src, ref_e, kernel, cv::Point(-1, -1), 1, kBorder);
      ASSERT_TRUE(morph.dilate(src, out_d));
      ASSERT_TRUE(morph.erode(src, out_e));
      EXPECT_EQ(cv::countNonZero(ref_d != out_d), 0) << k << " seed " << seed;
      EXPECT_EQ(cv::countNonZero(ref_e != out_e), 0) << k << " seed " << seed;
    }
  }
}

TEST(FixedMorphology, ClosingInPlaceAndWithoutAllocations) {
  RectMorphology morph(320, 256, 25, 25);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(25, 25));
  const cv::Mat src = marker_image(320, 256, 7);
  cv::Mat ref, tmp;
  cv::dilate(src, tmp, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
  cv::erode(tmp, ref, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
  cv::Mat out = src.clone();
  morph.dilate(out, out);
  morph.erode(out, out);
  EXPECT_EQ(cv::countNonZero(ref != out), 0);
  cv::Mat a(256, 320, CV_8U), b(256, 320, CV_8U);
  AllocationCounter::start();
  for (int i = 0; i < 100; ++i) {
    morph.dilate(src, a);
    morph.erode(a, b);
    morph.erode(src, a);
  }
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  EXPECT_FALSE(morph.dilate(random_image(321, 10, 1), a));  // larger than the maximum
}

// --- contours ---------------------------------------------------------------------

void expect_same_contours(const cv::Mat& binary, cv::Point offset, ContourTracer& tracer, const char* what) {
  std::vector<std::vector<cv::Point>> ref;
  std::vector<cv::Vec4i> ref_h;
  cv::findContours(binary, ref, ref_h, cv::RETR_TREE, cv::CHAIN_APPROX_SIMPLE, offset);
  ASSERT_TRUE(tracer.trace(binary, offset));
  ASSERT_FALSE(tracer.truncated());
  ASSERT_EQ(tracer.size(), static_cast<int>(ref.size())) << what;
  for (int i = 0; i < tracer.size(); ++i) {
    const auto c = tracer.contour(i);
    const auto& r = ref[static_cast<std::size_t>(i)];
    ASSERT_EQ(c.size(), r.size()) << what << " contour " << i;
    for (std::size_t k = 0; k < c.size(); ++k) ASSERT_EQ(c[k], r[k]) << what << " contour " << i << " point " << k;
    ASSERT_EQ(tracer.hierarchy()[static_cast<std::size_t>(i)], ref_h[static_cast<std::size_t>(i)]) << what << " " << i;
    // Moments, bit for bit, on every contour.
    const cv::Moments m = contour_moments(c), mr = cv::moments(r);
    ASSERT_EQ(m.m00, mr.m00);
    ASSERT_EQ(m.m10, mr.m10);
    ASSERT_EQ(m.m01, mr.m01);
    ASSERT_EQ(m.m20, mr.m20);
    ASSERT_EQ(m.m11, mr.m11);
    ASSERT_EQ(m.m02, mr.m02);
    ASSERT_EQ(m.m30, mr.m30);
    ASSERT_EQ(m.m21, mr.m21);
    ASSERT_EQ(m.m12, mr.m12);
    ASSERT_EQ(m.m03, mr.m03);
    ASSERT_EQ(m.mu20, mr.mu20);
    ASSERT_EQ(m.nu11, mr.nu11);
  }
}

TEST(FixedContours, MarkerImagesIdenticalToOpenCV) {
  ContourTracer tracer(640, 480, 20000, 400000);
  for (int seed = 0; seed < 8; ++seed) {
    const cv::Mat img = marker_image(640, 480, seed);
    cv::Mat binary;
    cv::compare(img, 120, binary, cv::CMP_LT);
    expect_same_contours(binary, cv::Point(17, -3), tracer, "marker");
  }
}

TEST(FixedContours, RandomImagesIdenticalToOpenCV) {
  ContourTracer tracer(300, 200, 50000, 400000);
  cv::RNG rng(5);
  for (int seed = 0; seed < 12; ++seed) {
    // From sparse specks to dense noise; thresholded blurred noise gives nested blobs.
    cv::Mat noise = random_image(300, 200, 1000 + seed), binary;
    if (seed % 3 == 0) cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.5);
    const int t = seed % 3 == 0 ? 128 : static_cast<int>(rng.uniform(20, 236));
    cv::compare(noise, t, binary, cv::CMP_LT);
    expect_same_contours(binary, cv::Point(0, 0), tracer, "random");
  }
  // Edge cases: empty, all set, one pixel, one row, foreground touching the frame.
  cv::Mat z = cv::Mat::zeros(20, 30, CV_8U);
  expect_same_contours(z, {}, tracer, "empty");
  expect_same_contours(cv::Mat(20, 30, CV_8U, cv::Scalar(255)), {}, tracer, "full");
  z.at<unsigned char>(5, 7) = 1;
  expect_same_contours(z, {}, tracer, "pixel");
  expect_same_contours(random_image(50, 1, 3) > 100, {}, tracer, "row");
  expect_same_contours(random_image(1, 50, 4) > 100, {}, tracer, "column");
}

TEST(FixedContours, ReportsTruncationInsteadOfAllocating) {
  const cv::Mat binary = random_image(300, 200, 77) < 60;
  std::vector<std::vector<cv::Point>> ref;
  cv::findContours(binary.clone(), ref, cv::RETR_TREE, cv::CHAIN_APPROX_SIMPLE);
  ASSERT_GT(ref.size(), 50u);
  ContourTracer few(300, 200, 50, 1000000);
  ASSERT_TRUE(few.trace(binary));
  EXPECT_TRUE(few.truncated());
  EXPECT_EQ(few.size(), 50);
  ContourTracer short_points(300, 200, 100000, 100);
  ASSERT_TRUE(short_points.trace(binary));
  EXPECT_TRUE(short_points.truncated());
  EXPECT_LE(short_points.points().size(), 100u);
  for (const cv::Vec4i& h : few.hierarchy())
    for (int k = 0; k < 4; ++k) EXPECT_LT(h[k], few.size());
}

TEST(FixedContours, NoAllocationsAfterTheFirstCall) {
  const cv::Mat img = marker_image(1280, 1024, 11);
  cv::Mat binary;
  cv::compare(img, 120, binary, cv::CMP_LT);
  ContourTracer tracer(1280, 1024, 4096, 1 << 20);
  tracer.trace(binary, {5, 5});
  ASSERT_GT(tracer.size(), 10);
  double sum = 0;
  AllocationCounter::start();
  for (int i = 0; i < 100; ++i) {
    tracer.trace(binary, {5, 5});
    for (int c = 0; c < tracer.size(); ++c) sum += contour_moments(tracer.contour(c)).m00;
  }
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  EXPECT_GT(sum, 0);
}

// cv::compare into a preallocated destination and cv::moments on a point vector:
// OpenCV's own calls, kept if they do not allocate.
TEST(OpenCVCalls, CompareAndMomentsDoNotAllocate) {
  const cv::Mat img = marker_image(640, 480, 2), thr = marker_image(640, 480, 3);
  cv::Mat binary(480, 640, CV_8U);
  const cv::Rect r(3, 4, 600, 400);
  cv::Mat dst = binary(r);
  cv::compare(img(r), thr(r), dst, cv::CMP_LT);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  ASSERT_FALSE(contours.empty());
  double sum = 0;
  AllocationCounter::start();
  for (int i = 0; i < 100; ++i) cv::compare(img(r), thr(r), dst, cv::CMP_LT);
  const std::uint64_t compare_allocations = AllocationCounter::stop();
  AllocationCounter::start();
  for (int i = 0; i < 100; ++i)
    for (const auto& c : contours) sum += cv::moments(c).m00;
  const std::uint64_t moments_allocations = AllocationCounter::stop();
  std::cout << "[ info ] cv::compare: " << compare_allocations
            << " allocations in 100 calls; cv::moments: " << moments_allocations << " in " << 100 * contours.size()
            << " calls\n";
  EXPECT_EQ(compare_allocations, 0u);
  EXPECT_EQ(moments_allocations, 0u);
  EXPECT_GT(sum, 0);
}

// Why the stand-ins exist: OpenCV's own calls, with every output preallocated,
// still allocate per call (reported, not asserted: it varies with the build).
TEST(OpenCVCalls, ReplacedCallsAllocatePerCall) {
  const cv::Mat image = marker_image(640, 480, 8);
  cv::Mat small(120, 160, CV_8U), odd(114, 151, CV_8U), a(120, 160, CV_8U), full(480, 640, CV_8U), binary;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(25, 25));
  cv::compare(image, 120, binary, cv::CMP_LT);
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  contours.reserve(4096);
  hierarchy.reserve(4096);
  std::vector<cv::Point2f> corner{{320.f, 240.f}};
  const cv::TermCriteria criteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001);
  const auto count = [](auto&& f) {
    f();
    AllocationCounter::start();
    for (int i = 0; i < 10; ++i) f();
    return AllocationCounter::stop() / 10.0;
  };
  std::cout << "[ info ] OpenCV allocations per call: resize AREA "
            << count([&] { cv::resize(image, small, small.size(), 0, 0, cv::INTER_AREA); }) << " (integer ratio), "
            << count([&] { cv::resize(image(cv::Rect(0, 0, 601, 455)), odd, odd.size(), 0, 0, cv::INTER_AREA); })
            << " (fractional), dilate " << count([&] {
                 cv::dilate(small, a, kernel, {-1, -1}, 1, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
               })
            << ", resize LINEAR " << count([&] { cv::resize(small, full, full.size(), 0, 0, cv::INTER_LINEAR); })
            << ", findContours "
            << count([&] { cv::findContours(binary, contours, hierarchy, cv::RETR_TREE, cv::CHAIN_APPROX_SIMPLE); })
            << ", cornerSubPix "
            << count([&] { cv::cornerSubPix(image, corner, cv::Size(8, 8), cv::Size(-1, -1), criteria); }) << "\n";
}

// --- cornerSubPix -----------------------------------------------------------------

// A blurred checker corner at a sub-pixel position, rotated, in a light ring.
cv::Mat corner_image(cv::Point2d c, double angle, double r, int w, int h) {
  constexpr int kSuper = 8;
  cv::Mat hi(h * kSuper, w * kSuper, CV_8U);
  const double ca = std::cos(angle), sa = std::sin(angle);
  for (int y = 0; y < hi.rows; ++y) {
    for (int x = 0; x < hi.cols; ++x) {
      const double px = (x + 0.5) / kSuper - 0.5 - c.x, py = (y + 0.5) / kSuper - 0.5 - c.y;
      const double u = ca * px + sa * py, v = -sa * px + ca * py, d = std::hypot(px, py);
      unsigned char g = (u * v > 0) ? 40 : 210;
      if (d > r) g = d < 1.3 * r ? 30 : 220;
      hi.at<unsigned char>(y, x) = g;
    }
  }
  cv::Mat lo;
  cv::resize(hi, lo, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(lo, lo, cv::Size(0, 0), 0.8);
  return lo;
}

TEST(FixedCornerSubPix, MatchesOpenCVWithinAThousandthOfAPixel) {
  CornerRefiner refiner(40);
  const cv::TermCriteria criteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001);
  cv::RNG rng(4);
  double worst = 0;
  for (int k = 0; k < 40; ++k) {
    const cv::Point2d c(rng.uniform(40.0, 60.0), rng.uniform(40.0, 60.0));
    const double r = rng.uniform(6.0, 25.0);
    const cv::Mat img = k % 4 == 3 ? random_image(100, 100, k) : corner_image(c, rng.uniform(0.0, 3.0), r, 100, 100);
    const int win = std::max(2, static_cast<int>(std::lround(0.55 * r)));
    const cv::Point2f guess(static_cast<float>(c.x + rng.uniform(-2.0, 2.0)),
                            static_cast<float>(c.y + rng.uniform(-2.0, 2.0)));
    std::vector<cv::Point2f> ref{guess};
    cv::cornerSubPix(img, ref, cv::Size(win, win), cv::Size(-1, -1), criteria);
    cv::Point2f mine[1] = {guess};
    ASSERT_TRUE(refiner.refine(img, mine, cv::Size(win, win), cv::Size(-1, -1), criteria));
    const double e = std::hypot(mine[0].x - ref[0].x, mine[0].y - ref[0].y);
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-3) << "case " << k << " win " << win;
  }
  std::cout << "[ info ] cornerSubPix worst difference " << worst << " px\n";
  // Near the image edge (replicated border) and with a zero zone.
  const cv::Mat img = corner_image({4.3, 50.2}, 0.3, 12, 100, 100);
  std::vector<cv::Point2f> ref{{5.0f, 50.0f}};
  cv::cornerSubPix(img, ref, cv::Size(6, 6), cv::Size(1, 1), criteria);
  cv::Point2f mine[1] = {{5.0f, 50.0f}};
  ASSERT_TRUE(refiner.refine(img, mine, cv::Size(6, 6), cv::Size(1, 1), criteria));
  EXPECT_LT(std::hypot(mine[0].x - ref[0].x, mine[0].y - ref[0].y), 1e-3);
}

TEST(FixedCornerSubPix, NoAllocationsAfterTheFirstCall) {
  CornerRefiner refiner(40);
  const cv::TermCriteria criteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001);
  const cv::Mat img = corner_image({50.3, 49.6}, 0.4, 20, 100, 100);
  cv::Point2f p[1] = {{51.0f, 49.0f}};
  refiner.refine(img, p, cv::Size(11, 11), cv::Size(-1, -1), criteria);
  AllocationCounter::start();
  for (int i = 0; i < 100; ++i) {
    p[0] = {51.0f, 49.0f};
    refiner.refine(img, p, cv::Size(11, 11), cv::Size(-1, -1), criteria);
  }
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  EXPECT_NEAR(p[0].x, 50.3, 0.1);
  EXPECT_NEAR(p[0].y, 49.6, 0.1);
  EXPECT_FALSE(refiner.refine(img, p, cv::Size(41, 41), cv::Size(-1, -1), criteria));  // beyond the maximum
}

// --- the detector's pipeline, both ways --------------------------------------------

// The detector's stages (background, binarise, contours, corner refinement) on a
// region whose size is not a multiple of the decimation, once with OpenCV and once
// with the stand-ins swapped in as the report proposes: identical at every stage.
TEST(FixedPipeline, DetectorStagesIdenticalToOpenCVWithoutAllocations) {
  constexpr int kDecimation = 4, kKernel = 25;  // DetectorConfig defaults: (ceil(90 / 4) + 2) | 1
  constexpr int kBorder = cv::BORDER_REPLICATE | cv::BORDER_ISOLATED;
  const cv::Mat image = marker_image(640, 480, 21);
  const cv::Rect region(13, 7, 601, 455);
  const cv::Mat roi = image(region);
  const cv::Size small_size((roi.cols + kDecimation - 1) / kDecimation, (roi.rows + kDecimation - 1) / kDecimation);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(kKernel, kKernel));
  RectMorphology morph(160, 120, kKernel, kKernel);
  ContourTracer tracer(640, 480, 4096, 640 * 480);
  CornerRefiner refiner(30);
  const cv::TermCriteria criteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001);

  struct Buffers {
    cv::Mat small, scratch, background, minimum, threshold, full, binary;
    Buffers(cv::Size s) {
      for (cv::Mat* m : {&small, &scratch, &background, &minimum, &threshold}) m->create(s, CV_8U);
      full.create(s * kDecimation, CV_8U);
      binary.create(s * kDecimation, CV_8U);
    }
  };
  Buffers cv_buf(small_size), fx_buf(small_size);
  const auto threshold_small = [&](Buffers& b) {
    for (int y = 0; y < small_size.height; ++y)
      for (int x = 0; x < small_size.width; ++x) {
        const double bg = b.background.at<unsigned char>(y, x), mn = b.minimum.at<unsigned char>(y, x);
        const double top_hat = std::max({0.5 * (bg - mn), 0.1 * bg, 6.0});
        b.threshold.at<unsigned char>(y, x) = static_cast<unsigned char>(std::max(0.0, bg - top_hat));
      }
  };
  const cv::Rect lit({0, 0}, roi.size());
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  const auto run_opencv = [&] {
    cv::resize(roi, cv_buf.small, small_size, 0, 0, cv::INTER_AREA);
    cv::dilate(cv_buf.small, cv_buf.scratch, kernel, cv::Point(-1, -1), 1, kBorder);
    cv::erode(cv_buf.scratch, cv_buf.background, kernel, cv::Point(-1, -1), 1, kBorder);
    cv::erode(cv_buf.small, cv_buf.minimum, kernel, cv::Point(-1, -1), 1, kBorder);
    threshold_small(cv_buf);
    cv::resize(cv_buf.threshold, cv_buf.full, cv_buf.full.size(), 0, 0, cv::INTER_LINEAR);
    cv::Mat bin = cv_buf.binary(lit);
    cv::compare(roi, cv_buf.full(lit), bin, cv::CMP_LT);
    cv::findContours(bin, contours, hierarchy, cv::RETR_TREE, cv::CHAIN_APPROX_SIMPLE, region.tl());
  };
  const auto run_fixed = [&] {
    resize_area(roi, fx_buf.small);
    morph.dilate(fx_buf.small, fx_buf.scratch);
    morph.erode(fx_buf.scratch, fx_buf.background);
    morph.erode(fx_buf.small, fx_buf.minimum);
    threshold_small(fx_buf);
    resize_linear(fx_buf.threshold, fx_buf.full);
    cv::Mat bin = fx_buf.binary(lit);
    cv::compare(roi, fx_buf.full(lit), bin, cv::CMP_LT);
    tracer.trace(bin, region.tl());
  };
  run_opencv();
  run_fixed();
  for (auto [a, b] : {std::pair{&cv_buf.small, &fx_buf.small},
                      {&cv_buf.background, &fx_buf.background},
                      {&cv_buf.minimum, &fx_buf.minimum},
                      {&cv_buf.full, &fx_buf.full}})
    EXPECT_EQ(cv::countNonZero(*a != *b), 0);
  EXPECT_EQ(cv::countNonZero(cv_buf.binary(lit) != fx_buf.binary(lit)), 0);
  ASSERT_FALSE(tracer.truncated());
  ASSERT_EQ(tracer.size(), static_cast<int>(contours.size()));
  int rings = 0;
  for (int i = 0; i < tracer.size(); ++i) {
    const auto c = tracer.contour(i);
    ASSERT_TRUE(std::equal(c.begin(), c.end(), contours[static_cast<std::size_t>(i)].begin(),
                           contours[static_cast<std::size_t>(i)].end()));
    ASSERT_EQ(tracer.hierarchy()[static_cast<std::size_t>(i)], hierarchy[static_cast<std::size_t>(i)]);
    // Corner refinement from each sizeable hole's centroid, as the ring stage does.
    const int child = tracer.hierarchy()[static_cast<std::size_t>(i)][2];
    if (child < 0) continue;
    const cv::Moments m = contour_moments(tracer.contour(child));
    if (m.m00 < 30) continue;
    ++rings;
    const cv::Point2f guess(static_cast<float>(m.m10 / m.m00), static_cast<float>(m.m01 / m.m00));
    const int win = std::max(2, static_cast<int>(std::lround(0.55 * 0.737 * std::sqrt(m.m00 / CV_PI))));
    std::vector<cv::Point2f> ref{guess};
    cv::cornerSubPix(image, ref, cv::Size(win, win), cv::Size(-1, -1), criteria);
    cv::Point2f mine[1] = {guess};
    ASSERT_TRUE(refiner.refine(image, mine, cv::Size(win, win), cv::Size(-1, -1), criteria));
    EXPECT_LT(std::hypot(mine[0].x - ref[0].x, mine[0].y - ref[0].y), 1e-3);
  }
  EXPECT_GT(rings, 3);

  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  for (int i = 0; i < 20; ++i) run_opencv();
  const double opencv_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / 20;
  AllocationCounter::start();
  t0 = Clock::now();
  for (int i = 0; i < 100; ++i) run_fixed();
  const double fixed_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / 100;
  EXPECT_EQ(AllocationCounter::stop(), 0u);
  std::cout << "[ info ] stages on 601x455: OpenCV " << opencv_ms << " ms, fixed " << fixed_ms << " ms per frame\n";
}

}  // namespace
}  // namespace fabmark::markers::fixed
