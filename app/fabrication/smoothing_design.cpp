// SPDX-License-Identifier: MIT
#include "app/fabrication/smoothing_design.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "app/markers/marker_geometry.hpp"

namespace fabmark::fabrication {
namespace {

// One row of markers across the image centre, one per tilt, at distance d.
std::vector<markers::MarkerPlacement> row_of_markers(double size_mm, double d, const std::vector<double>& tilts_deg) {
  std::vector<markers::MarkerPlacement> row;
  const double spacing = 2.5 * size_mm;
  for (std::size_t i = 0; i < tilts_deg.size(); ++i) {
    const double t = tilts_deg[i] * std::numbers::pi / 180;
    markers::MarkerPlacement m;
    m.centre = {(static_cast<double>(i) - 0.5 * static_cast<double>(tilts_deg.size() - 1)) * spacing, 0, d};
    m.normal = {0, std::sin(t), -std::cos(t)};  // towards the camera, tilted about x
    m.tangent = {1, 0, 0};
    m.size = size_mm;
    row.push_back(m);
  }
  return row;
}

SmoothingTrial try_sigma(double size_mm, double sigma_s, const SmoothingDesignConfig& c, markers::MarkerDetector& det) {
  SmoothingTrial trial;
  trial.sigma_s = sigma_s;
  const markers::MarkerTexture texture(markers::kNaiveMarkerReflectance, sigma_s);
  cv::Mat image;
  for (const double d : c.distances_mm) {
    const auto row = row_of_markers(size_mm, d, c.tilts_deg);
    for (int seed = 0; seed < c.noise_seeds; ++seed) {
      markers::ChartLighting light = c.lighting;
      light.seed = static_cast<std::uint64_t>(seed) + 1;
      markers::render_marker_chart(c.camera, row, texture, light, image);
      const auto found = det.detect(image);
      for (const auto& m : row) {
        const auto truth = c.camera.project(m.centre);
        if (!truth) continue;
        ++trial.views;
        double best = 1e30;
        for (const auto& f : found) best = std::min(best, (f.centre - *truth).norm());
        if (best < 3) {  // the same marker: rings are 20+ px across
          ++trial.found;
          trial.max_error_px = std::max(trial.max_error_px, best);
        }
      }
    }
  }
  return trial;
}

}  // namespace

Result<SmoothingDesign> design_smoothing(double size_mm, const SmoothingDesignConfig& c) {
  if (c.camera.width <= 0 || c.camera.height <= 0 || c.sigma_step_s <= 0) {
    return Status::error(ErrorCode::invalid_argument, "smoothing design: expected a camera and a positive step");
  }
  markers::MarkerDetector det(c.detector, c.camera.width, c.camera.height);
  SmoothingDesign out;
  out.size_mm = size_mm;
  for (double sigma = 0; sigma <= c.max_sigma_s + 1e-9; sigma += c.sigma_step_s) {
    const SmoothingTrial t = try_sigma(size_mm, sigma, c, det);
    out.trials.push_back(t);
    if (t.views == 0 || t.found < t.views || t.max_error_px > c.max_error_px) break;
    out.sigma_s = sigma;
    out.detectable = true;
  }
  return out;
}

}  // namespace fabmark::fabrication
