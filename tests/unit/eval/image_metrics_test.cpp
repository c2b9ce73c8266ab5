// SPDX-License-Identifier: MIT
// The image metrics eval compensation reports: CIEDE2000 against the published test
// pairs, PSNR and SSIM against their closed forms on images whose statistics are
// known exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "app/eval/image_metrics.hpp"

namespace fabmark::eval {
namespace {

// Sharma, Wu, Dalal (2005), Table 1: pairs 1, 2, 7, 17 and 25 of the 34, given to
// four decimals there, hence the 1e-4 tolerance.
TEST(Ciede2000, MatchesThePublishedTestPairs) {
  struct Pair {
    cv::Vec3d a, b;
    double delta_e;
  };
  const Pair pairs[] = {
      {{50.0, 2.6772, -79.7751}, {50.0, 0.0, -82.7485}, 2.0425},
      {{50.0, 3.1571, -77.2803}, {50.0, 0.0, -82.7485}, 2.8615},
      {{50.0, 0.0, 0.0}, {50.0, -1.0, 2.0}, 2.3669},
      {{50.0, 2.5, 0.0}, {73.0, 25.0, -18.0}, 27.1492},
      {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
  };
  for (const auto& p : pairs) {
    EXPECT_NEAR(ciede2000(p.a, p.b), p.delta_e, 1e-4) << p.a << " " << p.b;
    EXPECT_NEAR(ciede2000(p.b, p.a), p.delta_e, 1e-4) << "symmetric";
  }
  EXPECT_EQ(ciede2000({40, 10, -5}, {40, 10, -5}), 0.0);
}

// White is L* = 100 and black L* = 0 with no chroma (to rounding: the white point
// is the matrix's own), and every grey has no chroma either.
TEST(SrgbToLab, GreysLieOnTheGreyAxis) {
  const cv::Vec3d white = srgb_to_lab({255, 255, 255}), black = srgb_to_lab({0, 0, 0});
  EXPECT_NEAR(white[0], 100.0, 1e-9);
  for (int v = 0; v < 256; v += 17) {
    const cv::Vec3d grey = srgb_to_lab(cv::Vec3b::all(static_cast<std::uint8_t>(v)));
    EXPECT_NEAR(grey[1], 0.0, 1e-9) << v;
    EXPECT_NEAR(grey[2], 0.0, 1e-9) << v;
  }
  EXPECT_NEAR(black[0], 0.0, 1e-9);
  // Mid-grey 119 is about L* = 50 (the sRGB curve's well-known midpoint).
  EXPECT_NEAR(srgb_to_lab({119, 119, 119})[0], 50.0, 0.5);
}

TEST(CompareImages, ClosedFormsOnAConstantOffset) {
  const cv::Mat target(64, 64, CV_8UC3, cv::Scalar::all(100)), capture(64, 64, CV_8UC3, cv::Scalar::all(110));
  cv::Mat mask = cv::Mat::zeros(64, 64, CV_8U);
  mask(cv::Rect(16, 16, 32, 32)).setTo(255);
  const ImageMetrics m = compare_images(capture, target, mask);
  EXPECT_EQ(m.pixels, 32 * 32);
  // MSE = 10^2 in every channel.
  EXPECT_NEAR(m.psnr_db, 10 * std::log10(255.0 * 255.0 / 100.0), 1e-9);
  // Both images are flat: the structure and contrast terms are 1 and SSIM is the
  // luminance term (2 mu_x mu_y + C1) / (mu_x^2 + mu_y^2 + C1), C1 = (0.01 * 255)^2.
  const double c1 = 2.55 * 2.55;
  EXPECT_NEAR(m.ssim, (2 * 100.0 * 110.0 + c1) / (100.0 * 100.0 + 110.0 * 110.0 + c1), 1e-6);
  EXPECT_NEAR(m.delta_e00, ciede2000(srgb_to_lab({110, 110, 110}), srgb_to_lab({100, 100, 100})), 1e-9);
  EXPECT_GT(m.delta_e00, 1.0);  // ten levels of grey is a visible step

  const ImageMetrics same = compare_images(target, target, mask);
  EXPECT_EQ(same.psnr_db, kMaxPsnrDb);
  EXPECT_NEAR(same.ssim, 1.0, 1e-9);
  EXPECT_EQ(same.delta_e00, 0.0);
}

TEST(CompareImages, OnlyTheMaskCountsAndBadInputIsEmpty) {
  cv::Mat target(32, 32, CV_8UC3, cv::Scalar::all(50)), capture = target.clone();
  capture(cv::Rect(0, 0, 8, 8)).setTo(cv::Scalar::all(250));  // outside the mask
  cv::Mat mask = cv::Mat::zeros(32, 32, CV_8U);
  mask(cv::Rect(20, 20, 10, 10)).setTo(1);
  EXPECT_EQ(compare_images(capture, target, mask).psnr_db, kMaxPsnrDb);
  EXPECT_EQ(compare_images(capture, target, cv::Mat::zeros(32, 32, CV_8U)).pixels, 0);
  EXPECT_EQ(compare_images(capture, target, cv::Mat::zeros(16, 16, CV_8U)).pixels, 0);
  EXPECT_EQ(compare_images(cv::Mat(32, 32, CV_8UC1), target, mask).pixels, 0);
}

}  // namespace
}  // namespace fabmark::eval
