// SPDX-License-Identifier: MIT
// A chart of markers seen by one pinhole camera: every marker drawn on its own
// tangent plane (MarkerPlacement already in the camera frame), under uneven
// illumination, with optical blur and sensor noise. It is the detector's reference
// image for unit tests and benchmarks, where the virtual rig's whole-object
// rendering is more than the test needs: it has exact ground truth (the projected
// centres) and no occlusion, so an error is the detector's, not the scene's.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/markers/layout.hpp"
#include "app/markers/marker_geometry.hpp"

namespace fabmark::markers {

struct ChartLighting {
  double level = 210;          // background grey level at the image centre (8-bit)
  double gradient = 0.35;      // fraction lost from the left edge to the right: an off-axis IR source
  double vignetting = 0.25;    // fraction lost at the image corners
  double contrast = 1.0;       // 1 = the texture's contrast; < 1 flattens it (covering's scattering)
  double blur_sigma_px = 0.6;  // optical PSF
  double noise_sd = 1.0;       // grey levels, Gaussian
  int supersample = 4;         // per pixel and axis: area coverage of the texture
  std::uint64_t seed = 1;
};

// Renders `markers` (camera frame, mm) into `out` (CV_8UC1, camera size). Markers
// facing away from the camera are skipped. Distortion is honoured (rays through
// each sub-pixel are undistorted), so pixel truth equals camera.project(centre).
void render_marker_chart(const geometry::PinholeCamera& camera, std::span<const MarkerPlacement> markers,
                         const MarkerTexture& texture, const ChartLighting& lighting, cv::Mat& out);

// A whole layout at a pose: each marker moved into the camera frame by
// camera_from_model and drawn on its tangent plane (no occlusion between markers:
// fine for convex objects such as the cone).
void render_layout_chart(const geometry::PinholeCamera& camera, const geometry::RigidTransform& camera_from_model,
                         const MarkerLayout& layout, const MarkerTexture& texture, const ChartLighting& lighting,
                         cv::Mat& out);

}  // namespace fabmark::markers
