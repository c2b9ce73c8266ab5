// SPDX-License-Identifier: MIT
// The faithful validity check, the paper's own definition (section 3.2.2): render
// the IR stereo pair of the marked model at the viewpoint with the virtual rig,
// run the full tracker from scratch (registration.hpp: detect, stereo match,
// identify, fit, refine), and compare the pose with the truth. A viewpoint is
// valid when the tracker answers `ok` with
//   - rotation error at most `max_rotation_rad` (default 1 degree), and
//   - translation error at the object's bounding-box centre at most
//     `max_translation_mm` (default 2 mm; the paper's projected cross-hairs were
//     within 0.8-1.4 mm on average, section 4.2).
// With several objects, the other objects' trackers run on the same images too,
// and the viewpoint is invalid if any of them claims a pose (the one object
// would be mistaken for another).
//
// This library renders with app/sim: unlike the rest of app/, placement is an
// offline tool whose definition of validity is a rendering.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "app/markers/marker_geometry.hpp"
#include "app/placement/viewpoints.hpp"
#include "app/placement/worker_pool.hpp"
#include "app/registration/registration.hpp"
#include "app/rig/virtual_world.hpp"

namespace fabmark::eval {

struct FaithfulConfig {
  double max_rotation_rad = 0.01745;
  double max_translation_mm = 2.0;
  markers::Appearance appearance = markers::Appearance::naive;
  registration::RegistrationConfig registration;
  std::uint64_t seed = 1;  // sensor noise; viewpoint v uses seed + v
};

struct FaithfulResult {
  bool valid = false;
  registration::PoseStatus status = registration::PoseStatus::not_found;
  double rotation_error_rad = 0;
  double translation_error_mm = 0;
  int visible_both = 0;   // markers the truth says both cameras see
  bool confused = false;  // another object's tracker claimed a pose
};

// Judges every viewpoint for one layout, the viewpoints spread over the pool's
// threads (each renders with its own virtual rig).
// `progress`, if given, is called after each viewpoint with (done, total), from
// one thread at a time.
using FaithfulProgress = std::function<void(std::size_t, std::size_t)>;
std::vector<FaithfulResult> judge_faithfully(const rig::VirtualWorld& rig, const geometry::TriangleMesh& mesh,
                                             const markers::MarkerLayout& layout,
                                             std::span<const placement::Viewpoint> views, const FaithfulConfig& config,
                                             placement::WorkerPool& pool,
                                             std::span<const markers::MarkerLayout> others = {},
                                             const FaithfulProgress& progress = {});

}  // namespace fabmark::eval
