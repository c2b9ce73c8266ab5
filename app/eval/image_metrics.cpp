// SPDX-License-Identifier: MIT
#include "app/eval/image_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace fabmark::eval {
namespace {

double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }
double radians(double deg) { return deg * std::numbers::pi / 180.0; }

// IEC 61966-2-1: the sRGB decoding, per byte.
const std::array<double, 256>& srgb_linear() {
  static const std::array<double, 256> table = [] {
    std::array<double, 256> t{};
    for (std::size_t k = 0; k < 256; ++k) {
      const double c = static_cast<double>(k) / 255.0;
      t[k] = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    }
    return t;
  }();
  return table;
}

double lab_f(double t) {
  constexpr double delta = 6.0 / 29.0;
  return t > delta * delta * delta ? std::cbrt(t) : t / (3 * delta * delta) + 4.0 / 29.0;
}

// Mean SSIM of one channel over the mask (Wang et al. 2004, eq. 13 with their
// constants K1 = 0.01, K2 = 0.03 for 8-bit data).
double channel_ssim(const cv::Mat& x8, const cv::Mat& y8, const cv::Mat& mask) {
  constexpr double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  cv::Mat x, y;
  x8.convertTo(x, CV_32F);
  y8.convertTo(y, CV_32F);
  const auto blur = [](const cv::Mat& in) {
    cv::Mat out;
    cv::GaussianBlur(in, out, cv::Size(11, 11), 1.5, 1.5, cv::BORDER_REFLECT);
    return out;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat sxx = blur(x.mul(x)) - mx.mul(mx), syy = blur(y.mul(y)) - my.mul(my), sxy = blur(x.mul(y)) - mx.mul(my);
  double sum = 0;
  int n = 0;
  for (int r = 0; r < x.rows; ++r) {
    const auto* m = mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < x.cols; ++c) {
      if (m[c] == 0) continue;
      const double ux = mx.at<float>(r, c), uy = my.at<float>(r, c);
      const double num = (2 * ux * uy + c1) * (2 * sxy.at<float>(r, c) + c2);
      const double den = (ux * ux + uy * uy + c1) * (sxx.at<float>(r, c) + syy.at<float>(r, c) + c2);
      sum += num / den;
      ++n;
    }
  }
  return n > 0 ? sum / n : 0;
}

}  // namespace

cv::Vec3d srgb_to_lab(const cv::Vec3b& rgb) {
  const auto& lin = srgb_linear();
  const double r = lin[rgb[0]], g = lin[rgb[1]], b = lin[rgb[2]];
  // Linear sRGB to XYZ (D65, the matrix derived from the sRGB primaries to seven
  // decimals), each row divided by its sum: the white point of the same matrix, so
  // sRGB white is exactly a* = b* = 0.
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / (0.4124564 + 0.3575761 + 0.1804375);
  const double y = (0.2126729 * r + 0.7151522 * g + 0.0721750 * b) / (0.2126729 + 0.7151522 + 0.0721750);
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / (0.0193339 + 0.1191920 + 0.9503041);
  const double fx = lab_f(x), fy = lab_f(y), fz = lab_f(z);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

double ciede2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2) {
  // Sharma, Wu, Dalal, "The CIEDE2000 color-difference formula", eqs. (1)-(22).
  const double L1 = lab1[0], a1 = lab1[1], b1 = lab1[2], L2 = lab2[0], a2 = lab2[1], b2 = lab2[2];
  const double pow25_7 = std::pow(25.0, 7);
  const double c_bar = (std::hypot(a1, b1) + std::hypot(a2, b2)) / 2;
  const double g = 0.5 * (1 - std::sqrt(std::pow(c_bar, 7) / (std::pow(c_bar, 7) + pow25_7)));
  const double a1p = (1 + g) * a1, a2p = (1 + g) * a2;
  const double c1p = std::hypot(a1p, b1), c2p = std::hypot(a2p, b2);
  const auto hue = [](double b, double ap) {
    if (b == 0 && ap == 0) return 0.0;
    const double h = degrees(std::atan2(b, ap));
    return h < 0 ? h + 360 : h;
  };
  const double h1p = hue(b1, a1p), h2p = hue(b2, a2p);
  const double dLp = L2 - L1, dCp = c2p - c1p;
  double dhp = 0;
  if (c1p * c2p != 0) {
    dhp = h2p - h1p;
    if (dhp > 180) dhp -= 360;
    if (dhp < -180) dhp += 360;
  }
  const double dHp = 2 * std::sqrt(c1p * c2p) * std::sin(radians(dhp / 2));
  const double l_bar = (L1 + L2) / 2, cp_bar = (c1p + c2p) / 2;
  double hp_bar = h1p + h2p;
  if (c1p * c2p != 0) {
    if (std::abs(h1p - h2p) <= 180) {
      hp_bar = (h1p + h2p) / 2;
    } else {
      hp_bar = h1p + h2p < 360 ? (h1p + h2p + 360) / 2 : (h1p + h2p - 360) / 2;
    }
  }
  const double t = 1 - 0.17 * std::cos(radians(hp_bar - 30)) + 0.24 * std::cos(radians(2 * hp_bar)) +
                   0.32 * std::cos(radians(3 * hp_bar + 6)) - 0.20 * std::cos(radians(4 * hp_bar - 63));
  const double d_theta = 30 * std::exp(-std::pow((hp_bar - 275) / 25, 2));
  const double rc = 2 * std::sqrt(std::pow(cp_bar, 7) / (std::pow(cp_bar, 7) + pow25_7));
  const double sl = 1 + 0.015 * (l_bar - 50) * (l_bar - 50) / std::sqrt(20 + (l_bar - 50) * (l_bar - 50));
  const double sc = 1 + 0.045 * cp_bar, sh = 1 + 0.015 * cp_bar * t;
  const double rt = -std::sin(radians(2 * d_theta)) * rc;
  const double l = dLp / sl, c = dCp / sc, h = dHp / sh;
  return std::sqrt(l * l + c * c + h * h + rt * c * h);
}

ImageMetrics compare_images(const cv::Mat& capture_rgb, const cv::Mat& target_rgb, const cv::Mat& mask) {
  ImageMetrics m;
  if (capture_rgb.type() != CV_8UC3 || target_rgb.type() != CV_8UC3 || mask.type() != CV_8U ||
      capture_rgb.size() != target_rgb.size() || mask.size() != capture_rgb.size())
    return m;
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return m;
  // The window's reach around the masked pixels, so SSIM sees what the eye does.
  const cv::Rect roi = (box + cv::Size(10, 10) - cv::Point(5, 5)) & cv::Rect(0, 0, mask.cols, mask.rows);
  const cv::Mat cap = capture_rgb(roi), tgt = target_rgb(roi), msk = mask(roi);
  double sq = 0, de = 0;
  int n = 0;
  for (int r = 0; r < roi.height; ++r) {
    const auto* c = cap.ptr<cv::Vec3b>(r);
    const auto* t = tgt.ptr<cv::Vec3b>(r);
    const auto* k = msk.ptr<std::uint8_t>(r);
    for (int x = 0; x < roi.width; ++x) {
      if (k[x] == 0) continue;
      for (int ch = 0; ch < 3; ++ch) {
        const double d = static_cast<double>(c[x][ch]) - t[x][ch];
        sq += d * d;
      }
      de += ciede2000(srgb_to_lab(c[x]), srgb_to_lab(t[x]));
      ++n;
    }
  }
  m.pixels = n;
  if (n == 0) return m;
  const double mse = sq / (3.0 * n);
  m.psnr_db = mse > 0 ? std::min(kMaxPsnrDb, 10 * std::log10(255.0 * 255.0 / mse)) : kMaxPsnrDb;
  m.delta_e00 = de / n;
  std::vector<cv::Mat> cs, ts;
  cv::split(cap, cs);
  cv::split(tgt, ts);
  double ssim = 0;
  for (int ch = 0; ch < 3; ++ch)
    ssim += channel_ssim(cs[static_cast<std::size_t>(ch)], ts[static_cast<std::size_t>(ch)], msk);
  m.ssim = ssim / 3;
  return m;
}

}  // namespace fabmark::eval
