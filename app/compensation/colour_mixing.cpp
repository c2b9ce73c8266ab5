// SPDX-License-Identifier: MIT
#include "app/compensation/colour_mixing.hpp"

#include <Eigen/LU>
#include <cmath>

namespace fabmark::compensation {

std::size_t ColourMixing::valid_pixels() const noexcept {
  std::size_t n = 0;
  for (const auto v : valid) n += v != 0 ? 1 : 0;
  return n;
}

Status ColourMixing::validate() const {
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (width <= 0 || height <= 0 || !(plane_distance_mm > 0) || !std::isfinite(plane_distance_mm)) {
    return Status::error(ErrorCode::invalid_argument, "colour mixing: size %dx%d, plane distance %g mm", width, height,
                         plane_distance_mm);
  }
  if (V.size() != n || E.size() != n || distance_mm.size() != n || valid.size() != n) {
    return Status::error(ErrorCode::invalid_argument,
                         "colour mixing: per-pixel arrays have %zu/%zu/%zu/%zu entries; expected %zu", V.size(),
                         E.size(), distance_mm.size(), valid.size(), n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (valid[i] == 0) continue;
    if (!V[i].allFinite() || !E[i].allFinite() || !(distance_mm[i] > 0) || !std::isfinite(distance_mm[i])) {
      return Status::error(ErrorCode::invalid_argument, "colour mixing: pixel %zu has a non-finite V, E or distance",
                           i);
    }
  }
  return Status::ok();
}

std::array<std::uint8_t, 3> calibration_projection(CalibrationColour c, std::uint8_t level) noexcept {
  switch (c) {
    case CalibrationColour::white: return {level, level, level};
    case CalibrationColour::black: return {0, 0, 0};
    case CalibrationColour::red: return {level, 0, 0};
    case CalibrationColour::green: return {0, level, 0};
    case CalibrationColour::blue: return {0, 0, level};
  }
  return {0, 0, 0};
}

Result<ColourMixing> calibrate_colour_mixing(std::span<const cv::Mat> captures, const geometry::PinholeCamera& camera,
                                             double plane_distance_mm, const ColourMixingOptions& options) {
  if (captures.size() != kCalibrationColours) {
    return Status::error(ErrorCode::invalid_argument,
                         "colour mixing: %zu captures; expected 5 (white, black, red, green, blue)", captures.size());
  }
  for (std::size_t k = 0; k < captures.size(); ++k) {
    if (captures[k].type() != CV_8UC3 || captures[k].cols != camera.width || captures[k].rows != camera.height) {
      return Status::error(ErrorCode::invalid_argument,
                           "colour mixing: capture %zu is %dx%d type %d; expected %dx%d CV_8UC3", k, captures[k].cols,
                           captures[k].rows, captures[k].type(), camera.width, camera.height);
    }
  }
  if (options.level < 32) {
    return Status::error(ErrorCode::invalid_argument, "colour mixing: projection level %d; below 32 the fit is noise",
                         options.level);
  }
  if (!(plane_distance_mm > 0)) {
    return Status::error(ErrorCode::invalid_argument, "colour mixing: plane distance %g mm", plane_distance_mm);
  }
  // Least squares C_K = [P^T 1] [V_K; E_K] over the five projections; the design
  // matrix is the same for every pixel, so its pseudo-inverse is computed once.
  Eigen::Matrix<double, 5, 4> X;
  for (int k = 0; k < kCalibrationColours; ++k) {
    const auto p = calibration_projection(static_cast<CalibrationColour>(k), options.level);
    X.row(k) << p[0] / 255.0, p[1] / 255.0, p[2] / 255.0, 1.0;
  }
  const Eigen::Matrix<double, 4, 5> pinv = (X.transpose() * X).inverse() * X.transpose();

  ColourMixing out;
  out.width = camera.width;
  out.height = camera.height;
  out.plane_distance_mm = plane_distance_mm;
  const auto n = static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  out.V.assign(n, Eigen::Matrix3f::Zero());
  out.E.assign(n, Eigen::Vector3f::Zero());
  out.distance_mm.assign(n, 0.f);
  out.valid.assign(n, 0);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(camera.width) + static_cast<std::size_t>(x);
      const auto ray = camera.ray(Eigen::Vector2d(x, y));
      if (!ray || ray->z() <= 0) continue;
      out.distance_mm[i] = static_cast<float>(plane_distance_mm / ray->z());
      Eigen::Matrix<double, 5, 3> c;
      bool saturated = false;
      for (int k = 0; k < kCalibrationColours; ++k) {
        const auto& px = captures[static_cast<std::size_t>(k)].at<cv::Vec3b>(y, x);
        for (int ch = 0; ch < 3; ++ch) {
          saturated = saturated || px[ch] >= options.saturation_level;
          c(k, ch) = px[ch] / 255.0;
        }
      }
      if (saturated) continue;
      const Eigen::Matrix<double, 4, 3> theta = pinv * c;  // column K: V_K0 V_K1 V_K2 E_K
      const Eigen::Matrix3d V = theta.topRows<3>().transpose();
      if (std::fabs(V.determinant()) < options.min_determinant) continue;
      out.V[i] = V.cast<float>();
      out.E[i] = theta.row(3).transpose().cast<float>().cwiseMax(0.f);
      out.valid[i] = 1;
    }
  }
  return out;
}

}  // namespace fabmark::compensation
