// SPDX-License-Identifier: MIT
// The rig file's top level: version, calibration blocks, projector, radiometry,
// and the optional devices and virtual sections.
#include "app/rig/rig_file.hpp"

#include <algorithm>
#include <cmath>

#include "app/rig/rig_file_io.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::rig {
namespace {

constexpr std::size_t kMaxRigFileBytes = std::size_t{4} << 20;

using T = yaml::KeyType;

// The calibrated part's keys, once: the readers take their names and ranges from
// here, and app/rig/README.md's table is this one (RigFile.TheReadmeTableIsTheSchemas).
// What a key's reader checks beyond the type and range is said in its meaning.
constexpr yaml::Key kKeys[] = {
    {"fabmark_rig_version",
     T::integer,
     {1, 1000},
     "required",
     "the file's format: 2 (version 1 is read too; a newer one is refused)"},
    {"square_size", T::number, {1e-6, 1e6}, "1", "the calibration board's square, mm: the unit of every `T`"},
    {"stereo_reprojection_error", T::number, {0, 1e4}, "0: not calibrated", "IR-left/IR-right stereo RMS, px"},
    {"rgb_reprojection_error", T::number, {0, 1e4}, "0", "IR-left/RGB stereo RMS, px"},
    {"ir_left",
     T::map,
     {},
     "none",
     "IR-left's calibration, the `<camera>` keys below; the reference (`R` the identity)"},
    {"ir_right", T::map, {}, "none", "IR-right's; a calibrated one stands apart from IR-left (non-zero `T`)"},
    {"rgb", T::map, {}, "none", "the RGB camera's"},
    {"projector", T::map, {}, "none", "the projector's model, the `projector/` keys"},
    {"radiometry", T::map, {}, "none", "paper eq. (1), C = A (V P + E): the `radiometry/` keys"},
    {"devices", T::map, {}, "none (the virtual rig)", "how to open the real devices (the next table)"},
    {"virtual", T::map, {}, "none", "the simulator's physics (below)"},
    {"<camera>/image_size", T::matrix, {}, "required", "`[width, height]`, integers 8 to 16384"},
    {"<camera>/camera_matrix",
     T::matrix,
     {},
     "required",
     "`[fx 0 cx; 0 fy cy; 0 0 1]`: zero skew, focal lengths 0.05 to 50 times the larger image side, the principal "
     "point inside the image"},
    {"<camera>/distortion_coefficients",
     T::matrix,
     {},
     "required",
     "k1 k2 p1 p2 k3: abs(k1), abs(k2) at most 100, abs(k3) 1000, abs(p1), abs(p2) 1"},
    {"<camera>/R", T::matrix, {}, "required", "3 x 3 rotation: X_camera = R X_ir_left + T"},
    {"<camera>/T", T::matrix, {}, "required", "3 x 1, in `square_size` units (mm)"},
    {"<camera>/reprojection_error", T::number, {0, 1e4}, "0", "its calibration's RMS, px"},
    {"<camera>/views_used", T::integer, {0, 1 << 20}, "0", "the views its calibration kept"},
    {"<camera>/pose_calibrated", T::flag, {}, "`false`", "R and T were measured (always for IR-left, the reference)"},
    {"projector/model",
     T::text,
     {},
     "required",
     "`coaxial` (shares the RGB camera's optics through a beam splitter, the paper's rig) or `pinhole` (its own "
     "intrinsics, distortion, R and T)"},
    {"projector/image_size", T::matrix, {}, "required", "as a camera's"},
    {"projector/camera_matrix", T::matrix, {}, "required", "as a camera's"},
    {"projector/distortion_coefficients", T::matrix, {}, "`pinhole`: required", "as a camera's"},
    {"projector/R", T::matrix, {}, "`pinhole`: required", "X_projector = R X_ir_left + T"},
    {"projector/T", T::matrix, {}, "`pinhole`: required", "3 x 1, mm"},
    {"projector/reprojection_error", T::number, {0, 1e4}, "0: not measured", "its calibration's RMS, projector px"},
    {"projector/pixel_map",
     T::text,
     {},
     "none",
     "the Gray-code RGB-camera-to-projector map's file (relative: beside the rig file)"},
    {"radiometry/V", T::matrix, {}, "required", "3 x 3 colour mixing, the medians of the per-pixel fit; not singular"},
    {"radiometry/E", T::matrix, {}, "required", "3 x 1, the environment light"},
    {"radiometry/reference_distance_mm",
     T::number,
     {1, 1e5},
     "required",
     "the white surface's distance from the RGB camera (by IR stereo), mm"},
    {"radiometry/colour_mixing",
     T::text,
     {},
     "none",
     "V and E per RGB-camera pixel: a file (relative: beside the rig file)"},
    {"radiometry/gamma",
     T::matrix,
     {},
     "[1, 1, 1]",
     "the projector's response per channel, each 0.2 to 5: byte v gives (v / 255)^gamma"},
};

const yaml::Key& key(std::string_view path) { return yaml::key_at(kKeys, path); }

// The keys a version-1 file had at its top level for the simulator.
constexpr const char* kVersion1SimKeys[] = {"ir_sources", "ir_ambient", "ir_background", "frame_rate_hz",
                                            "ir_sensor",  "rgb_sensor", "radiometry"};

Result<ProjectorBlock> read_projector(const yaml::Fields& f, bool version1) {
  ProjectorBlock p;
  if (version1) {
    // Version 1 (the simulator's writer) had only the intrinsics of a projector
    // coaxial with the RGB camera.
    FABMARK_TRY(io::read_intrinsics(f, p.camera, false));
    return p;
  }
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "projector/")));
  std::string model;
  FABMARK_TRY(f.text("model", model, yaml::Need::required));
  if (model == "coaxial") {
    p.model = ProjectorModel::coaxial;
    FABMARK_TRY(io::read_intrinsics(f, p.camera, false));
  } else if (model == "pinhole") {
    p.model = ProjectorModel::pinhole;
    FABMARK_TRY(io::read_intrinsics(f, p.camera, true));
    FABMARK_TRY(io::read_pose(f, p.from_ir_left, yaml::Need::required));
  } else {
    return f.error(ErrorCode::invalid_argument, "model",
                   "'%s': expected coaxial (shares the RGB camera's optics) or "
                   "pinhole (its own intrinsics, distortion, R and T)",
                   model.c_str());
  }
  FABMARK_TRY(f.number(key("projector/reprojection_error"), p.rms));
  FABMARK_TRY(f.text("pixel_map", p.pixel_map, yaml::Need::optional));
  return p;
}

Result<RadiometryBlock> read_radiometry(const yaml::Fields& f) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "radiometry/")));
  RadiometryBlock r;
  cv::Mat v, e;
  FABMARK_TRY(f.matrix("V", 3, 3, v));
  FABMARK_TRY(f.matrix("E", 3, 1, e));
  r.V = io::to_matrix3(v);
  r.E = io::to_vector3(e);
  FABMARK_TRY(f.number(key("radiometry/reference_distance_mm"), r.reference_distance_mm, yaml::Need::required));
  FABMARK_TRY(f.text("colour_mixing", r.colour_mixing, yaml::Need::optional));
  if (f.has("gamma")) {
    cv::Mat g;
    FABMARK_TRY(f.matrix("gamma", 3, 1, g));
    r.gamma = io::to_vector3(g);
    for (int c = 0; c < 3; ++c) {
      if (!(r.gamma(c) >= 0.2 && r.gamma(c) <= 5))
        return f.error(ErrorCode::invalid_argument, "gamma", "%g: a projector's response exponent is within 0.2 to 5",
                       r.gamma(c));
    }
  }
  if (std::abs(r.V.determinant()) < 1e-9)
    return f.error(ErrorCode::invalid_argument, "V", "the colour-mixing matrix is singular (re-run its calibration)");
  return r;
}

}  // namespace

namespace io {
std::span<const yaml::Key> calibration_keys() { return kKeys; }
}  // namespace io

std::span<const yaml::Key> rig_file_keys() { return kKeys; }

Result<RigFile> parse_rig_file(const std::string& text, const std::string& name) {
  cv::FileStorage fs;
  FABMARK_TRY(yaml::parse_yaml(text, name, fs));
  const yaml::Fields root(name, fs.root(), "");
  int version = 0;
  FABMARK_TRY(root.integer(key("fabmark_rig_version"), version, yaml::Need::required));
  if (version > kRigFileVersion) {
    return root.error(ErrorCode::unsupported, "fabmark_rig_version",
                      "%d is newer than this fabmark reads (%d): update fabmark", version, kRigFileVersion);
  }
  const bool v1 = version == 1;
  if (!v1) {
    FABMARK_TRY(root.only_keys(yaml::keys_under(kKeys, "")));
  }
  RigFile rig;
  rig.read_version = version;
  FABMARK_TRY(root.number(key("square_size"), rig.square_size));
  FABMARK_TRY(root.number(key("stereo_reprojection_error"), rig.stereo_rms));
  FABMARK_TRY(root.number(key("rgb_reprojection_error"), rig.rgb_rms));
  for (auto [key, slot] : {std::pair{"ir_left", &rig.ir_left}, {"ir_right", &rig.ir_right}, {"rgb", &rig.rgb}}) {
    if (!root.has(key)) continue;
    auto c = io::read_camera_block(root.child(key));
    if (!c) return c.status();
    *slot = *c;
  }
  if (rig.ir_left && !rig.ir_left->from_ir_left.R.isIdentity(1e-9))
    return root.error(ErrorCode::invalid_argument, "ir_left/R", "ir_left is the reference: R must be the identity");
  if (rig.ir_right && rig.ir_right->pose_calibrated && !(rig.ir_right->from_ir_left.t.norm() > 1e-6))
    return root.error(ErrorCode::invalid_argument, "ir_right/T", "zero baseline: the IR cameras must stand apart");
  if (root.has("projector")) {
    auto p = read_projector(root.child("projector"), v1);
    if (!p) return p.status();
    rig.projector = *p;
  }
  if (!v1 && root.has("radiometry")) {
    auto r = read_radiometry(root.child("radiometry"));
    if (!r) return r.status();
    rig.radiometry = *r;
  }
  if (!v1 && root.has("devices")) {
    RigDevices d;
    FABMARK_TRY(io::read_devices(root.child("devices"), d));
    rig.devices = std::move(d);
  }
  bool has_virtual = !v1 && root.has("virtual");
  if (v1) {
    for (const char* k : kVersion1SimKeys) has_virtual = has_virtual || root.has(k);
  }
  if (has_virtual) {
    VirtualWorld w = VirtualWorld::paper_default();
    io::overlay_calibration(rig, w);
    FABMARK_TRY(io::read_virtual(v1 ? root : root.child("virtual"), v1, w));
    rig.virtual_world = std::move(w);
  }
  // A file of devices alone is what `fabmark bench hil` measures before any calibration.
  if (!rig.ir_left && !rig.ir_right && !rig.rgb && !rig.virtual_world && !rig.devices) {
    return Status::error(ErrorCode::not_found, "%s: no camera block (expected ir_left, ir_right and/or rgb)",
                         name.c_str());
  }
  return rig;
}

Result<RigFile> read_rig_file(const std::string& path) {
  auto text = read_file(path, kMaxRigFileBytes);
  if (!text) return text.status();
  auto rig = parse_rig_file(*text, path);
  if (rig) {
    const auto slash = path.rfind('/');
    rig->directory = slash == std::string::npos ? "" : path.substr(0, slash);
  }
  return rig;
}

Result<std::string> format_rig_file(const RigFile& rig) {
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "fabmark_rig_version" << kRigFileVersion << "square_size" << rig.square_size << "stereo_reprojection_error"
       << rig.stereo_rms << "rgb_reprojection_error" << rig.rgb_rms;
    if (rig.ir_left) io::write_camera_block(fs, "ir_left", *rig.ir_left);
    if (rig.ir_right) io::write_camera_block(fs, "ir_right", *rig.ir_right);
    if (rig.rgb) io::write_camera_block(fs, "rgb", *rig.rgb);
    if (rig.projector) {
      const ProjectorBlock& p = *rig.projector;
      const bool pinhole = p.model == ProjectorModel::pinhole;
      fs << "projector"
         << "{"
         << "model" << (pinhole ? "pinhole" : "coaxial");
      io::write_intrinsics(fs, p.camera, pinhole);
      if (pinhole) io::write_pose(fs, p.from_ir_left);
      fs << "reprojection_error" << p.rms;
      if (!p.pixel_map.empty()) fs << "pixel_map" << p.pixel_map;
      fs << "}";
    }
    if (rig.radiometry) {
      fs << "radiometry"
         << "{"
         << "V" << io::to_mat(rig.radiometry->V) << "E" << io::to_mat(rig.radiometry->E) << "reference_distance_mm"
         << rig.radiometry->reference_distance_mm;
      if (!rig.radiometry->colour_mixing.empty()) fs << "colour_mixing" << rig.radiometry->colour_mixing;
      fs << "gamma" << io::to_mat(rig.radiometry->gamma);
      fs << "}";
    }
    if (rig.devices) io::write_devices(fs, *rig.devices);
    if (rig.virtual_world) io::write_virtual(fs, *rig.virtual_world);
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Status::error(ErrorCode::internal, "rig file: cv::FileStorage failed: %s", e.msg.c_str());
  }
}

Status write_rig_file(const std::string& path, const RigFile& rig) {
  if (!rig.ir_left && !rig.ir_right && !rig.rgb)
    return Status::error(ErrorCode::invalid_argument, "%s: a rig file needs at least one camera", path.c_str());
  auto text = format_rig_file(rig);
  if (!text) return text.status();
  return write_file_atomic(path, std::string_view(*text));
}

std::array<std::array<std::uint8_t, 256>, 3> linearising_table(const RadiometryBlock& radiometry) {
  std::array<std::array<std::uint8_t, 256>, 3> t{};
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 256; ++k) {
      const double v = 255.0 * std::pow(k / 255.0, 1.0 / radiometry.gamma(c));
      t[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return t;
}

std::string rig_relative_path(const RigFile& file, const std::string& name) {
  if (name.empty() || name[0] == '/' || file.directory.empty()) return name;
  return file.directory + "/" + name;
}

Result<geometry::StereoPair> stereo_pair(const RigFile& file, const std::string& name) {
  if (!file.ir_left || !file.ir_right)
    return Status::error(ErrorCode::not_found, "%s: no %s block: calibrate the IR pair (fabmark calibrate)",
                         name.c_str(), file.ir_left ? "ir_right" : "ir_left");
  if (!file.ir_right->pose_calibrated)
    return Status::error(ErrorCode::not_found,
                         "%s: ir_right/pose_calibrated is 0: the IR pair's R, T were not measured (calibrate with "
                         "--left/--right pairs)",
                         name.c_str());
  return geometry::StereoPair{file.ir_left->camera, file.ir_right->camera, file.ir_right->from_ir_left};
}

Result<ApplianceCalibration> appliance_calibration(const RigFile& file, const std::string& name) {
  ApplianceCalibration c;
  auto ir = stereo_pair(file, name);
  if (!ir) return ir.status();
  c.ir = *ir;
  if (!file.projector)
    return Status::error(ErrorCode::not_found,
                         "%s: no 'projector' block: the appliance cannot project without the projector's model "
                         "(app/rig/README.md shows the block)",
                         name.c_str());
  c.projector_model = file.projector->model;
  c.projector = file.projector->camera;
  if (file.rgb) {
    c.rgb = file.rgb->camera;
    c.rgb_from_left = file.rgb->from_ir_left;
  }
  if (c.projector_model == ProjectorModel::coaxial) {
    if (!file.rgb || !file.rgb->pose_calibrated)
      return Status::error(ErrorCode::not_found,
                           "%s: the projector is coaxial with the RGB camera, but the rgb block (with its measured "
                           "R, T) is missing",
                           name.c_str());
    c.projector_from_left = file.rgb->from_ir_left;
  } else {
    c.projector_from_left = file.projector->from_ir_left;
  }
  c.radiometry = file.radiometry;
  return c;
}

VirtualWorld virtual_world(const RigFile& file) {
  if (file.virtual_world) return *file.virtual_world;
  VirtualWorld w = VirtualWorld::paper_default();
  io::overlay_calibration(file, w);
  return w;
}

RigFile perfect_rig_file(const VirtualWorld& world) {
  RigFile f;
  f.ir_left = CameraBlock{world.ir.left, {}, 0, 0, true};
  f.ir_right = CameraBlock{world.ir.right, world.ir.right_from_left, 0, 0, true};
  f.rgb = CameraBlock{world.rgb, world.rgb_from_left, 0, 0, true};
  f.projector = ProjectorBlock{ProjectorModel::coaxial, world.projector, world.rgb_from_left, 0, ""};
  f.radiometry = RadiometryBlock{world.radiometry.V, world.radiometry.E, world.radiometry.reference_distance_mm,
                                 Eigen::Vector3d::Constant(world.radiometry.projector_gamma), ""};
  f.virtual_world = world;
  return f;
}

}  // namespace fabmark::rig
