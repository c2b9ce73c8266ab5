// SPDX-License-Identifier: MIT
#include "app/compensation/pixel_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fabmark::compensation {

std::size_t PixelMap::valid_camera_pixels() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(projector_of_camera.begin(), projector_of_camera.end(), [](std::int32_t v) { return v >= 0; }));
}

std::size_t PixelMap::valid_projector_pixels() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(camera_of_projector.begin(), camera_of_projector.end(), [](std::int32_t v) { return v >= 0; }));
}

Status PixelMap::validate() const {
  if (camera_width <= 0 || camera_height <= 0 || projector_width <= 0 || projector_height <= 0) {
    return Status::error(ErrorCode::invalid_argument, "pixel map: sizes camera %dx%d projector %dx%d", camera_width,
                         camera_height, projector_width, projector_height);
  }
  const auto nc = static_cast<std::size_t>(camera_width) * static_cast<std::size_t>(camera_height);
  const auto np = static_cast<std::size_t>(projector_width) * static_cast<std::size_t>(projector_height);
  if (projector_of_camera.size() != nc || camera_of_projector.size() != np) {
    return Status::error(ErrorCode::invalid_argument, "pixel map: %zu/%zu entries; expected %zu/%zu",
                         projector_of_camera.size(), camera_of_projector.size(), nc, np);
  }
  for (std::size_t i = 0; i < nc; ++i) {
    if (projector_of_camera[i] < -1 || projector_of_camera[i] >= static_cast<std::int32_t>(np)) {
      return Status::error(ErrorCode::out_of_range, "pixel map: camera pixel %zu maps to %d (projector has %zu)", i,
                           projector_of_camera[i], np);
    }
  }
  for (std::size_t i = 0; i < np; ++i) {
    if (camera_of_projector[i] < -1 || camera_of_projector[i] >= static_cast<std::int32_t>(nc)) {
      return Status::error(ErrorCode::out_of_range, "pixel map: projector pixel %zu maps to %d (camera has %zu)", i,
                           camera_of_projector[i], nc);
    }
  }
  return Status::ok();
}

void build_inverse(PixelMap& map, int fill_radius) {
  const auto np = static_cast<std::size_t>(map.projector_width) * static_cast<std::size_t>(map.projector_height);
  std::vector<double> sx(np, 0), sy(np, 0);
  std::vector<int> count(np, 0);
  for (std::size_t i = 0; i < map.projector_of_camera.size(); ++i) {
    const std::int32_t p = map.projector_of_camera[i];
    if (p < 0) continue;
    const auto j = static_cast<std::size_t>(p);
    sx[j] += static_cast<double>(i % static_cast<std::size_t>(map.camera_width));
    sy[j] += static_cast<double>(i / static_cast<std::size_t>(map.camera_width));
    ++count[j];
  }
  map.camera_of_projector.assign(np, -1);
  auto camera_index = [&](double x, double y) {
    const int xc = std::clamp(static_cast<int>(std::lround(x)), 0, map.camera_width - 1);
    const int yc = std::clamp(static_cast<int>(std::lround(y)), 0, map.camera_height - 1);
    return yc * map.camera_width + xc;
  };
  for (std::size_t j = 0; j < np; ++j) {
    if (count[j] > 0) map.camera_of_projector[j] = camera_index(sx[j] / count[j], sy[j] / count[j]);
  }
  // Holes: each decoded neighbour predicts where the missing projector pixel lands
  // by stepping from its own camera position by the map's mean slope (camera pixels
  // per projector pixel, from adjacent decoded pairs: constant for a coaxial rig up
  // to distortion); the prediction is the mean of theirs.
  const int pw = map.projector_width, ph = map.projector_height;
  double slope_x = 0, slope_y = 0;
  std::size_t pairs_x = 0, pairs_y = 0;
  for (int y = 0; y + 1 < ph; ++y) {
    for (int x = 0; x + 1 < pw; ++x) {
      const auto j = static_cast<std::size_t>(y) * static_cast<std::size_t>(pw) + static_cast<std::size_t>(x);
      if (count[j] == 0) continue;
      if (count[j + 1] > 0) {
        slope_x += sx[j + 1] / count[j + 1] - sx[j] / count[j];
        ++pairs_x;
      }
      const auto below = j + static_cast<std::size_t>(pw);
      if (count[below] > 0) {
        slope_y += sy[below] / count[below] - sy[j] / count[j];
        ++pairs_y;
      }
    }
  }
  slope_x = pairs_x > 0 ? slope_x / static_cast<double>(pairs_x) : 1.0;
  slope_y = pairs_y > 0 ? slope_y / static_cast<double>(pairs_y) : 1.0;
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const auto j = static_cast<std::size_t>(y) * static_cast<std::size_t>(pw) + static_cast<std::size_t>(x);
      if (count[j] > 0) continue;
      double ax = 0, ay = 0;
      int k = 0;
      for (int dy = -fill_radius; dy <= fill_radius; ++dy) {
        for (int dx = -fill_radius; dx <= fill_radius; ++dx) {
          const int xn = x + dx, yn = y + dy;
          if (xn < 0 || yn < 0 || xn >= pw || yn >= ph) continue;
          const auto jn = static_cast<std::size_t>(yn) * static_cast<std::size_t>(pw) + static_cast<std::size_t>(xn);
          if (count[jn] == 0) continue;
          ax += sx[jn] / count[jn] - dx * slope_x;
          ay += sy[jn] / count[jn] - dy * slope_y;
          ++k;
        }
      }
      // At least two neighbours: a single one is more often a stray decode at a
      // silhouette than the interior of a surface.
      if (k >= 2) map.camera_of_projector[j] = camera_index(ax / k, ay / k);
    }
  }
}

Result<cv::Mat> camera_to_projector(const cv::Mat& camera_rgb, const PixelMap& map) {
  if (camera_rgb.type() != CV_8UC3 || camera_rgb.cols != map.camera_width || camera_rgb.rows != map.camera_height ||
      !camera_rgb.isContinuous())
    return Status::error(ErrorCode::invalid_argument,
                         "pixel map: a %dx%d continuous CV_8UC3 camera image is needed, got %dx%d of type %d",
                         map.camera_width, map.camera_height, camera_rgb.cols, camera_rgb.rows, camera_rgb.type());
  cv::Mat projector(map.projector_height, map.projector_width, CV_8UC3, cv::Scalar::all(0));
  const std::size_t pixels = std::min(map.camera_of_projector.size(), projector.total());
  for (std::size_t j = 0; j < pixels; ++j) {
    const std::int32_t c = map.camera_of_projector[j];
    if (c >= 0 && static_cast<std::size_t>(c) < camera_rgb.total())
      std::memcpy(projector.data + 3 * j, camera_rgb.data + 3 * static_cast<std::size_t>(c), 3);
  }
  return projector;
}

}  // namespace fabmark::compensation
