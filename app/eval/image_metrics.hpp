// SPDX-License-Identifier: MIT
// How close a compensated capture is to its target, in the measures the field
// reports beside the paper's mean error: PSNR and SSIM (the CompenNet papers),
// and the CIEDE2000 colour difference (about 1 is a just-noticeable difference).
// Both images are 8-bit RGB read as sRGB, the way a person sees them side by side.
#pragma once

#include <opencv2/core.hpp>

namespace fabmark::eval {

struct ImageMetrics {
  double psnr_db = 0;    // 10 log10(255^2 / MSE) over the pixels and channels, at most kMaxPsnrDb
  double ssim = 0;       // Wang et al. 2004: 11 x 11 Gaussian window, sigma 1.5, per channel, averaged
  double delta_e00 = 0;  // mean CIEDE2000 (Sharma, Wu, Dalal 2005) after sRGB -> CIELAB (D65)
  int pixels = 0;        // in the mask; 0: the metrics are undefined
};

// Identical images have an infinite PSNR; reported as this.
inline constexpr double kMaxPsnrDb = 100.0;

// Over the non-zero pixels of `mask` (CV_8U); SSIM's window reads the neighbours
// outside the mask too, as a viewer's eye does.
ImageMetrics compare_images(const cv::Mat& capture_rgb, const cv::Mat& target_rgb, const cv::Mat& mask);

// CIEDE2000 between two CIELAB colours.
double ciede2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2);
// An sRGB byte triple as CIELAB (D65 white).
cv::Vec3d srgb_to_lab(const cv::Vec3b& rgb);

}  // namespace fabmark::eval
