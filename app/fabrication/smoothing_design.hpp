// SPDX-License-Identifier: MIT
// The smoothing blur of paper section 3.2.1, chosen as the paper says: "as large
// as possible, while the center of the marker can be detected by the IR cameras
// from the expected measurement distance". For one marker size, sigma grows from
// 0 in steps; at each step the marker is rendered as the IR camera sees it
// (markers/marker_chart.hpp: the camera model with its distortion, uneven IR
// light, optical blur, sensor noise) at the near and far end of the working
// volume and at several tilts, and the detector (markers/detector.hpp) runs on
// it. The answer is the last sigma at which every view is detected with its
// centre within `max_error_px` of the truth.
//
// The chart renderer rather than the virtual rig's whole-object renderer: the
// fabrication module does not link the simulator (ARCHITECTURE.md), and one
// marker on its tangent plane is what the question is about; the caller passes the
// rig's IR camera (`fabmark export --sigma auto` takes the virtual rig's).
#pragma once

#include <vector>

#include "app/geometry/camera_model.hpp"
#include "app/markers/detector.hpp"
#include "app/markers/marker_chart.hpp"
#include "platform/status.hpp"

namespace fabmark::fabrication {

struct SmoothingDesignConfig {
  geometry::PinholeCamera camera;
  // Paper Fig. 7: the working volume is a 3 x 3 x 2 grid of 50 mm cells centred
  // 500 mm from the IR cameras: its depth runs from about 450 to 550 mm.
  std::vector<double> distances_mm = {450, 550};
  // Tilt of the marker from facing the camera: a marker on a curved object is
  // seen obliquely more often than not.
  std::vector<double> tilts_deg = {0, 30, 50};
  // The detector's own bound for the sharp marker (tests/unit/markers: max 0.25 px).
  double max_error_px = 0.25;
  double sigma_step_s = 0.01;
  double max_sigma_s = 0.2;
  int noise_seeds = 2;
  markers::ChartLighting lighting;
  markers::DetectorConfig detector;
};

struct SmoothingTrial {
  double sigma_s = 0;
  int views = 0, found = 0;
  double max_error_px = 0;  // over the views found
};

struct SmoothingDesign {
  double size_mm = 0;
  double sigma_s = 0;       // the largest blur still detectable
  bool detectable = false;  // false: even the sharp marker fails, sigma_s means nothing
  std::vector<SmoothingTrial> trials;
};

Result<SmoothingDesign> design_smoothing(double size_mm, const SmoothingDesignConfig& config);

}  // namespace fabmark::fabrication
