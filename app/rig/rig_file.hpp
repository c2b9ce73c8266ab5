// SPDX-License-Identifier: MIT
// The rig file: the one file every command reads (ARCHITECTURE.md, "One rig
// file"). Sections:
//   ir_left, ir_right, rgb   calibrated cameras (intrinsics, distortion, R/T to IR-left)
//   projector                the projector's model: coaxial with the RGB camera, or a
//                            pinhole of its own with distortion and pose
//   radiometry               V, E and their reference distance (paper eq. (1), (5))
//   devices                  optional: how to open the real devices (rig_devices.hpp)
//   virtual                  optional: the simulator's physics (virtual_world.hpp)
// YAML written by cv::FileStorage so OpenCV programs can read it; every key is
// documented in app/rig/README.md. One reader, one writer; writing is atomic.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/geometry/stereo.hpp"
#include "app/rig/rig_devices.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/rig/yaml_file.hpp"
#include "platform/status.hpp"

namespace fabmark::rig {

inline constexpr int kRigFileVersion = 2;

struct CameraBlock {
  geometry::PinholeCamera camera;         // camera_matrix, distortion_coefficients, image_size
  geometry::RigidTransform from_ir_left;  // R, T: X_this = R X_ir_left + T (identity for ir_left)
  double rms = 0;                         // reprojection_error of its calibration, px
  int views = 0;                          // views_used
  bool pose_calibrated = false;           // R, T measured (always for ir_left, the reference)
};

enum class ProjectorModel : std::uint8_t {
  coaxial,  // shares the RGB camera's optical centre and axes (the paper's beam splitter)
  pinhole,  // its own intrinsics, distortion and pose (the common rig)
};

struct ProjectorBlock {
  ProjectorModel model = ProjectorModel::coaxial;
  geometry::PinholeCamera camera;         // intrinsics (distortion only for pinhole)
  geometry::RigidTransform from_ir_left;  // pinhole only: X_projector = R X_ir_left + T
  double rms = 0;                         // reprojection_error of its calibration, projector px (0: not measured)
  // The Gray-code map between RGB-camera and projector pixels (compensation's
  // pixel_map.bin), a file name relative to the rig file; empty: not measured.
  std::string pixel_map;
};

struct RadiometryBlock {
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();
  Eigen::Vector3d E = Eigen::Vector3d::Zero();
  double reference_distance_mm = 1000;
  // The projector's response per channel: byte v gives (v / 255)^gamma of the
  // channel's light above its black (the light at byte 0 is part of E, as the
  // room's is). 1: linear (or not measured).
  Eigen::Vector3d gamma = Eigen::Vector3d::Ones();
  // V and E per RGB-camera pixel (compensation's colour_mixing.bin), relative to
  // the rig file; empty: only the medians above were measured.
  std::string colour_mixing;
};

struct RigFile {
  double square_size = 1;  // chessboard square of the calibration: the unit of every T
  double stereo_rms = 0;   // IR-left/IR-right stereo reprojection error, px (0: not calibrated)
  double rgb_rms = 0;      // IR-left/RGB stereo reprojection error, px
  std::optional<CameraBlock> ir_left;
  std::optional<CameraBlock> ir_right;
  std::optional<CameraBlock> rgb;
  std::optional<ProjectorBlock> projector;
  std::optional<RadiometryBlock> radiometry;
  std::optional<RigDevices> devices;
  std::optional<VirtualWorld> virtual_world;  // the `virtual:` section
  int read_version = kRigFileVersion;         // the version the file was read as
  std::string directory;                      // the folder it was read from: the files it names are there
};

// The bytes to send so the projector emits a linear ramp: table[c][k] is the byte
// whose light is k / 255 of channel c's range (the inverse of `gamma`).
std::array<std::array<std::uint8_t, 256>, 3> linearising_table(const RadiometryBlock& radiometry);

// A file the rig file names (pixel_map, colour_mixing), as a path to open.
std::string rig_relative_path(const RigFile& file, const std::string& name);

// What the appliance estimates with: the calibrated cameras and the projector's
// model. Messages say which block is missing and which command writes it.
struct ApplianceCalibration {
  geometry::StereoPair ir;
  geometry::PinholeCamera rgb;
  geometry::RigidTransform rgb_from_left;
  geometry::PinholeCamera projector;
  geometry::RigidTransform projector_from_left;
  ProjectorModel projector_model = ProjectorModel::coaxial;
  std::optional<RadiometryBlock> radiometry;
};
Result<geometry::StereoPair> stereo_pair(const RigFile& file, const std::string& name);
Result<ApplianceCalibration> appliance_calibration(const RigFile& file, const std::string& name);

// The world the virtual rig renders: the `virtual:` section, or, without one, the
// paper's world with the file's calibrated cameras and projector standing in for
// the truth (a perfectly calibrated virtual rig).
VirtualWorld virtual_world(const RigFile& file);
// A file whose calibration is exactly the world's (no devices; the world as its
// `virtual:` section): what `fabmark run` uses when no rig file is given.
RigFile perfect_rig_file(const VirtualWorld& world);

Result<std::string> format_rig_file(const RigFile& rig);
Status write_rig_file(const std::string& path, const RigFile& rig);
// Reads and checks a rig file. Version 1 files (fabmark calibrate and sim before
// the one rig file) are read: their top-level simulator keys become `virtual:`.
Result<RigFile> read_rig_file(const std::string& path);
Result<RigFile> parse_rig_file(const std::string& text, const std::string& name);

// The calibrated part's keys: the top level, the camera blocks, `projector:` and
// `radiometry:` (app/rig/README.md's table is this one).
std::span<const yaml::Key> rig_file_keys();
// The `devices:` section's keys (app/rig/README.md's table is this one).
std::span<const yaml::Key> rig_devices_keys();
// The `virtual:` section's keys (app/sim/README.md's table is this one).
std::span<const yaml::Key> rig_virtual_keys();

}  // namespace fabmark::rig
