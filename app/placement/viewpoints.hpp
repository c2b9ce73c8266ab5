// SPDX-License-Identifier: MIT
// The predefined viewpoints of the genetic placement (paper section 3.2.2: "we
// repeat this process for various predefined viewpoints"). A viewpoint is the
// object's pose in the IR-left frame, i.e. where the stereo rig stands relative to
// the object, generated deterministically:
//
//   direction  the direction from the object to the rig, in model coordinates, on
//              a Fibonacci spiral (golden-angle azimuth steps, area-uniform in
//              z = sin(elevation)) over the band of elevations
//              [elevation_min, elevation_max] above the model's horizon (the
//              objects stand on z = 0: nobody looks at them from under the table)
//   roll       about the line of sight, spread over [-roll_max, roll_max] by the
//              golden-ratio sequence (the object need not stand upright in the
//              cameras)
//   position   the object's bounding-box centre at the rig's working centre plus
//              an offset within the paper's working volume (Fig. 7: a 3 x 3 x 2 grid
//              of 50 mm cells; the offsets span the cell centres, +-50 mm across
//              and up, 0..50 mm in depth), from a Halton sequence (bases 2, 3, 5)
//
// The rig's line of sight is the bisector of the pair's axes (as in `fabmark eval
// pose`); the model's up is turned to the image's up before the roll.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"

namespace fabmark::placement {

struct ViewpointConfig {
  int count = 240;
  double elevation_min_rad = -0.17;  // -10 degrees
  double elevation_max_rad = 1.22;   // 70 degrees
  double roll_max_rad = 0.52;        // 30 degrees
  Eigen::Vector3d offset_min = Eigen::Vector3d(-50, -50, 0);  // grid axes (x baseline, y down, z depth), mm
  Eigen::Vector3d offset_max = Eigen::Vector3d(50, 50, 50);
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

}  // namespace fabmark::placement
