// SPDX-License-Identifier: MIT
// What `fabmark place` and `fabmark eval placement` share: reading the placement
// options and preparing one object for the search (mesh, candidate sites,
// viewpoints, visibility table, fast model).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/eval/faithful_validity.hpp"
#include "app/geometry/mesh.hpp"
#include "app/placement/candidate_sites.hpp"
#include "app/placement/fast_model.hpp"
#include "app/placement/mgg.hpp"
#include "app/placement/viewpoints.hpp"
#include "app/placement/visibility_table.hpp"
#include "app/rig/virtual_world.hpp"

namespace fabmark::cli {

struct PlacementOptions {
  rig::VirtualWorld rig;
  std::vector<std::string> objects;  // "cone", "bunny" or mesh files
  std::string bunny_ply;
  placement::SiteConfig sites;
  placement::ViewpointConfig views;
  placement::DetectabilityConfig detect;
  placement::FastConfig fast;
  eval::FaithfulConfig faithful;
  placement::MggConfig mgg;
  int threads = 2;
};

// The option names PlacementOptions reads (for Args::reject_unknown).
const std::set<std::string>& placement_option_names();
const char* placement_option_help();
Result<PlacementOptions> read_placement_options(const Args& args);

struct PlacementObject {
  std::string name;
  geometry::TriangleMesh mesh;
  placement::CandidateSites sites;
  std::vector<placement::Viewpoint> views;
  std::unique_ptr<placement::VisibilityTable> table;
  std::unique_ptr<placement::FastModel> model;
};

Result<std::unique_ptr<PlacementObject>> prepare_placement_object(const std::string& name,
                                                                  const PlacementOptions& options);

// The evenly spread baseline (markers/spread.hpp) of `markers` markers at `size_mm`
// rounded to 0.5 mm, 0.5 mm smaller until they fit, down to --size-min.
Result<markers::MarkerLayout> spread_baseline(const PlacementObject& object, const PlacementOptions& options,
                                              int markers, double size_mm);

}  // namespace fabmark::cli
