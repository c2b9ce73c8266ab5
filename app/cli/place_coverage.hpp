// SPDX-License-Identifier: MIT
// `fabmark place --coverage F`: the fewest markers that still work. Each printed
// marker costs appearance (the paper's section 4.3: compensated markers never
// vanish completely), so the user wants the smallest count whose layout makes F of
// the servable held-out viewpoints valid (faithful: render + track;
// placement_held_out.hpp), and to know what the evenly spread layout would need.
//
// Valid coverage is taken as monotone in the marker count, so the count is found
// by bisection between --markers-min and --markers-max: a GA run with the count
// fixed (the same seed and sizes at every count), then its held-out score. The
// spread layout is bisected the same way, its markers at the GA answer's mean
// size (0.5 mm smaller until they fit), as `fabmark place`'s spread baseline. The printed area is the rings' discs,
// sum of pi s^2 / 4, and its share of the mesh's surface.
#pragma once

#include <string>
#include <vector>

#include "app/cli/placement_held_out.hpp"
#include "app/cli/placement_setup.hpp"
#include "app/markers/layout.hpp"
#include "app/placement/worker_pool.hpp"

namespace fabmark::cli {

struct CoverageStep {
  int markers = 0;
  int valid_servable = 0;  // faithful, on the servable held-out viewpoints
  bool reached = false;
  double area_mm2 = 0;
};

struct CoverageAnswer {
  bool reached = false;  // some count up to --markers-max reaches the coverage
  int markers = 0;       // the fewest that does (the largest tried when none does)
  markers::MarkerLayout layout;
  HeldOutScore score;
  double area_mm2 = 0;
  std::vector<CoverageStep> steps;  // in the order tried
};

struct CoverageResult {
  double coverage = 0;  // asked: valid / servable
  int servable = 0;
  double surface_mm2 = 0;
  CoverageAnswer ga, spread;
};

// The printed area of a layout's markers, mm^2.
double printed_area_mm2(const markers::MarkerLayout& layout);

Result<CoverageResult> search_coverage(const std::vector<std::unique_ptr<PlacementObject>>& objects,
                                       const std::vector<HeldOutViews>& held_out, const PlacementOptions& options,
                                       double coverage, placement::WorkerPool& pool);

// The command: the search, the layout written to `output`, `report`_viewpoints.png
// (the held-out verdicts of both answers), a table or --json. Exit status 0 when
// the coverage is reached, 1 when it is not (the largest count tried is written).
int run_place_coverage(const PlacementOptions& options, const std::vector<std::unique_ptr<PlacementObject>>& objects,
                       const std::vector<HeldOutViews>& held_out, double coverage, const std::string& output,
                       const std::string& report, bool json, placement::WorkerPool& pool);

}  // namespace fabmark::cli
