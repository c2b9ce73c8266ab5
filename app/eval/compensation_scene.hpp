// SPDX-License-Identifier: MIT
// The compensation evaluations' shared scene: where the cone stands in the virtual
// world and what scores a capture of it (the target at the true pose in the true
// camera). World side only: nothing here reaches the stage.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "app/compensation/pixel_map.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/status.hpp"

namespace fabmark::eval {

// The printed object's base colour in the virtual world (white PLA, slightly
// warm); the appliance assumes white, so A has this to learn too.
inline const Eigen::Vector3f kBaseColour(0.95f, 0.93f, 0.90f);

// The cone standing upright, seen from the side, its middle `distance` mm in front
// of the RGB camera, turned `spin` radians about its axis and shifted by
// (`shift_x_mm`, `shift_y_mm`) across the RGB camera's view. Model z (the axis)
// points up in the image. Where the object stands is the world's business, so this
// uses the true RGB camera.
geometry::RigidTransform cone_pose(const rig::VirtualWorld& world, double distance, double spin, double shift_x_mm,
                                   double shift_y_mm = 0);

// What scores one pose: the target at the true pose in the true camera and the
// pixels it is scored over.
struct Truth {
  render::SurfaceBuffer surface;
  cv::Mat target;
  cv::Mat object, markers, rest;  // CV_8U masks: object pixels a projector pixel reaches; printed; unprinted
};
Result<Truth> truth_at(sim::VirtualRig& world, const compensation::PixelMap& map);

// printf into a string: a line of the evaluations' progress log.
std::string format_line(const char* format, ...) __attribute__((format(printf, 1, 2)));

// Mean |a - b| of one channel over the mask's pixels (CV_8UC3 images, CV_8U mask).
double mean_abs(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, int channel);

}  // namespace fabmark::eval
