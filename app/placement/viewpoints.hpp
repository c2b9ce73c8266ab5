// SPDX-License-Identifier: MIT
// The predefined viewpoints of the genetic placement (paper section 3.2.2: "we
// repeat this process for various predefined viewpoints"). A viewpoint is the
// object's pose in the IR-left frame, i.e. where the stereo rig stands relative to
// the object, generated deterministically:
//
//   direction  the direction from the object to the rig, in model coordinates, on
//              a Fibonacci spiral (golden-angle azimuth steps, area-uniform in
//              z = sin(elevation)) over the band of elevations
//              [elevation_min, elevation_max] about the model's horizon: from
//              45 degrees below (the object tipped or held up, as the paper's
//              +-40 degree test orientations do, Fig. 7b) to 80 degrees above;
//              straight from below is left out (the base carries no markers)
//   roll       about the line of sight, spread over [-roll_max, roll_max] (40
//              degrees) by the golden-ratio sequence (the object need not stand
//              upright in the cameras)
//   position   the object's bounding-box centre at the rig's working centre plus
//              an offset within the paper's working volume (Fig. 7: a 3 x 3 x 2 grid
//              of 50 mm cells, 150 x 150 x 100 mm, cell 5 at the centre of the
//              near layer), from a Halton sequence (bases 2, 3, 5)
//
// The rig's line of sight is the bisector of the pair's axes (as in `fabmark eval
// pose`); the model's up is turned to the image's up before the roll.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"

namespace fabmark::placement {

struct ViewpointConfig {
  int count = 240;
  double elevation_min_rad = -0.785;                            // -45 degrees
  double elevation_max_rad = 1.396;                             // 80 degrees
  double roll_max_rad = 0.698;                                  // 40 degrees
  Eigen::Vector3d offset_min = Eigen::Vector3d(-75, -75, -25);  // grid axes (x baseline, y down, z depth), mm
  Eigen::Vector3d offset_max = Eigen::Vector3d(75, 75, 75);
};

struct Viewpoint {
  geometry::RigidTransform model_to_left;
  double azimuth_rad = 0, elevation_rad = 0, roll_rad = 0;  // of the rig as seen from the object
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

// The grid axes in the IR-left frame: x along the baseline, z along the bisector of
// the two cameras' directions to the working centre, y = z x x.
Eigen::Matrix3d working_axes(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left);

std::vector<Viewpoint> make_viewpoints(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left,
                                       const Eigen::Vector3d& object_centre_model, const ViewpointConfig& config);

// A second set over the same band of directions, roll and working volume, drawn
// independently: each viewpoint's direction (z = sin(elevation) uniform, so
// area-uniform as the spiral is), roll and offset are fresh uniform draws keyed by
// (seed, index). A layout searched on make_viewpoints' set is scored on these
// (held out: the search never saw them).
std::vector<Viewpoint> draw_viewpoints(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left,
                                       const Eigen::Vector3d& object_centre_model, const ViewpointConfig& config,
                                       std::uint64_t seed);

}  // namespace fabmark::placement
