// SPDX-License-Identifier: MIT
// The pictures of `fabmark place`: where the valid and invalid viewpoints are
// (one panel per layout, the rig's direction as seen from the object: azimuth
// across, elevation up; a dot's fill is the faithful verdict, its ring the fast
// one), and how the best and mean fitness grew over the loops.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/placement/mgg.hpp"
#include "app/placement/viewpoints.hpp"

namespace fabmark::cli {

struct ViewpointPanel {
  std::string title;  // "bunny GA (21 markers)"
  std::vector<placement::Viewpoint> views;
  std::vector<bool> faithful_valid;
  std::vector<bool> fast_valid;
};

cv::Mat draw_viewpoint_maps(const std::vector<ViewpointPanel>& panels);
cv::Mat draw_fitness_history(const std::vector<placement::HistoryPoint>& history, int viewpoints);

}  // namespace fabmark::cli
