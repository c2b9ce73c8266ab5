// SPDX-License-Identifier: MIT
// Shared between the rig file's section readers and writers (not a public header):
// the camera block, matrices to and from cv::Mat, and the version-1 layout.
#pragma once

#include <opencv2/core.hpp>

#include "app/rig/rig_file.hpp"
#include "app/rig/yaml_file.hpp"

namespace fabmark::rig::io {

cv::Mat to_mat(const Eigen::Matrix3d& m);
cv::Mat to_mat(const Eigen::Vector3d& v);
Eigen::Matrix3d to_matrix3(const cv::Mat& m);
Eigen::Vector3d to_vector3(const cv::Mat& m);

// image_size, camera_matrix, distortion_coefficients (when `distortion`).
Status read_intrinsics(const yaml::Fields& f, geometry::PinholeCamera& cam, bool distortion);
// R (a rotation) and T.
Status read_pose(const yaml::Fields& f, geometry::RigidTransform& pose, yaml::Need need);
Result<CameraBlock> read_camera_block(const yaml::Fields& f);

void write_intrinsics(cv::FileStorage& fs, const geometry::PinholeCamera& c, bool distortion);
void write_pose(cv::FileStorage& fs, const geometry::RigidTransform& p);
void write_camera_block(cv::FileStorage& fs, const char* key, const CameraBlock& c);

// The calibrated part's schema (rig_file.cpp), for the camera blocks' reader.
std::span<const yaml::Key> calibration_keys();
// The `virtual:` section's keys (virtual_world_io.cpp), paths below `virtual/`.
std::span<const yaml::Key> virtual_keys();

Status read_devices(const yaml::Fields& f, RigDevices& out);
std::span<const yaml::Key> device_keys();
void write_devices(cv::FileStorage& fs, const RigDevices& d);

// `root` is the `virtual:` map (version 2) or the file's root (version 1, where the
// simulator's keys stood at the top level). `world` arrives with the calibration
// overlaid and gets the section's values on top.
Status read_virtual(const yaml::Fields& root, bool version1, VirtualWorld& world);
void write_virtual(cv::FileStorage& fs, const VirtualWorld& w);

// The calibrated cameras and projector stand in for the world's (a perfect calibration).
void overlay_calibration(const RigFile& file, VirtualWorld& world);

}  // namespace fabmark::rig::io
