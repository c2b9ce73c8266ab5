// SPDX-License-Identifier: MIT
// A small placement problem on the paper's cone, shared by the placement tests.
#pragma once

#include <memory>
#include <vector>

#include "app/geometry/primitives.hpp"
#include "app/placement/candidate_sites.hpp"
#include "app/placement/fast_model.hpp"
#include "app/placement/viewpoints.hpp"
#include "app/placement/visibility_table.hpp"
#include "app/rig/virtual_world.hpp"

namespace fabmark::placement::testing {

struct ConeProblem {
  rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  geometry::TriangleMesh mesh = geometry::make_cone();
  CandidateSites sites;
  std::vector<Viewpoint> views;
  std::unique_ptr<VisibilityTable> table;
  std::unique_ptr<FastModel> model;

  explicit ConeProblem(int viewpoints = 48, const CandidateSites* given = nullptr) {
    if (given) {
      sites = *given;
    } else {
      SiteConfig sc;
      sc.samples = 12000;
      sc.stride = 4;
      sites = *make_candidate_sites(mesh, "cone", sc);
    }
    ViewpointConfig vc;
    vc.count = viewpoints;
    views = make_viewpoints(rig.ir, rig.working_centre_left, mesh.bounds().centre().cast<double>(), vc);
    table = std::make_unique<VisibilityTable>(mesh, sites, views, rig.ir, DetectabilityConfig{}, 2);
    model = std::make_unique<FastModel>(sites, *table, FastConfig{});
  }
};

}  // namespace fabmark::placement::testing
