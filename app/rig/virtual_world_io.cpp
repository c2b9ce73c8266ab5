// SPDX-License-Identifier: MIT
// The `virtual:` section: the simulator's physics (app/sim/README.md explains each value).
#include <cmath>

#include "app/rig/rig_file_io.hpp"

namespace fabmark::rig::io {
namespace {

Status read_sensor(const yaml::Fields& f, SensorModel& s) {
  FABMARK_TRY(f.only_keys({"bits", "read_noise", "shot_noise", "blur_sigma_px"}));
  int bits = s.bits;
  FABMARK_TRY(f.integer("bits", 8, 10, bits));
  if (bits != 8 && bits != 10) return f.error(ErrorCode::invalid_argument, "bits", "expected 8 or 10");
  s.bits = bits;
  FABMARK_TRY(f.number("read_noise", 0, 100, s.read_noise));
  FABMARK_TRY(f.number("shot_noise", 0, 10, s.shot_noise));
  FABMARK_TRY(f.number("blur_sigma_px", 0, 10, s.blur_sigma_px));
  return Status::ok();
}

void write_sensor(cv::FileStorage& fs, const char* key, const SensorModel& s) {
  fs << key << "{"
     << "bits" << s.bits << "read_noise" << s.read_noise << "shot_noise" << s.shot_noise << "blur_sigma_px"
     << s.blur_sigma_px << "}";
}

Status read_vignetting(const yaml::Fields& f, Vignetting& v) {
  FABMARK_TRY(f.only_keys({"projector", "rgb", "ir"}));
  FABMARK_TRY(f.number("projector", 0, 4, v.projector));
  FABMARK_TRY(f.number("rgb", 0, 4, v.rgb));
  FABMARK_TRY(f.number("ir", 0, 4, v.ir));
  return Status::ok();
}

Status read_gloss(const yaml::Fields& f, Gloss& g) {
  FABMARK_TRY(f.only_keys({"fresnel_f0", "exponent"}));
  FABMARK_TRY(f.number("fresnel_f0", 0, 1, g.fresnel_f0));
  FABMARK_TRY(f.number("exponent", 1, 10000, g.exponent));
  return Status::ok();
}

Status read_print(const yaml::Fields& f, markers::PrintModel& p) {
  FABMARK_TRY(f.only_keys({"dot_gain", "ink_density_rgb", "edge_blur_s"}));
  FABMARK_TRY(f.number("dot_gain", 0, 0.5, p.dot_gain));
  FABMARK_TRY(f.number("edge_blur_s", 0, 0.5, p.edge_blur_s));
  cv::Mat k;
  FABMARK_TRY(f.matrix("ink_density_rgb", 3, 1, k, yaml::Need::optional));
  if (!k.empty()) {
    const Eigen::Vector3d v = to_vector3(k);
    if (!(v.minCoeff() >= 0 && v.maxCoeff() <= 2))
      return f.error(ErrorCode::invalid_argument, "ink_density_rgb", "expected three factors in [0, 2]");
    p.ink_density_rgb = v;
  }
  return Status::ok();
}

// A truth camera: intrinsics and, except for ir_left, its pose.
Status read_truth_camera(const yaml::Fields& f, geometry::PinholeCamera& cam, geometry::RigidTransform* pose,
                         bool distortion) {
  FABMARK_TRY(f.only_keys({"image_size", "camera_matrix", "distortion_coefficients", "R", "T"}));
  FABMARK_TRY(read_intrinsics(f, cam, distortion));
  if (pose != nullptr) FABMARK_TRY(read_pose(f, *pose, yaml::Need::required));
  return Status::ok();
}

}  // namespace

void overlay_calibration(const RigFile& file, VirtualWorld& world) {
  if (file.ir_left) world.ir.left = file.ir_left->camera;
  if (file.ir_right) {
    world.ir.right = file.ir_right->camera;
    if (file.ir_right->pose_calibrated) world.ir.right_from_left = file.ir_right->from_ir_left;
  }
  if (file.rgb) {
    world.rgb = file.rgb->camera;
    if (file.rgb->pose_calibrated) world.rgb_from_left = file.rgb->from_ir_left;
  }
  // The simulator's projector shares the RGB camera's optical centre; a pinhole
  // projector of its own is not simulated, so only a coaxial model stands in.
  if (file.projector && file.projector->model == ProjectorModel::coaxial) world.projector = file.projector->camera;
  if (file.radiometry) {
    world.radiometry.V = file.radiometry->V;
    world.radiometry.E = file.radiometry->E;
    world.radiometry.reference_distance_mm = file.radiometry->reference_distance_mm;
  }
}

Status read_virtual(const yaml::Fields& f, bool version1, VirtualWorld& w) {
  if (!version1) {
    FABMARK_TRY(f.only_keys({"ir_left", "ir_right", "rgb", "projector", "ir_sources", "ir_ambient", "ir_background",
                             "ir_exposure_gain", "frame_rate_hz", "working_centre", "ir_sensor", "rgb_sensor",
                             "radiometry", "vignetting", "gloss", "print", "ir_exposure_ms"}));
    if (f.has("ir_left")) FABMARK_TRY(read_truth_camera(f.child("ir_left"), w.ir.left, nullptr, true));
    if (f.has("ir_right")) FABMARK_TRY(read_truth_camera(f.child("ir_right"), w.ir.right, &w.ir.right_from_left, true));
    if (f.has("rgb")) FABMARK_TRY(read_truth_camera(f.child("rgb"), w.rgb, &w.rgb_from_left, true));
    if (f.has("projector")) FABMARK_TRY(read_truth_camera(f.child("projector"), w.projector, nullptr, false));
    cv::Mat c;
    FABMARK_TRY(f.matrix("working_centre", 3, 1, c, yaml::Need::optional));
    if (!c.empty()) w.working_centre_left = to_vector3(c);
  }
  const cv::FileNode sources = f.node("ir_sources");
  if (!sources.empty()) {
    if (!sources.isSeq())
      return f.error(ErrorCode::parse_error, "ir_sources", "expected a list of {position, intensity}");
    w.ir_sources.clear();
    int i = 0;
    for (const auto& s : sources) {
      const yaml::Fields src(f.file(), s,
                             f.where() + (f.where().empty() ? "" : "/") + "ir_sources[" + std::to_string(i++) + "]");
      FABMARK_TRY(src.only_keys({"position", "intensity"}));
      IrSource ir;
      cv::Mat p;
      FABMARK_TRY(src.matrix("position", 3, 1, p));
      ir.position_left = to_vector3(p);
      FABMARK_TRY(src.number("intensity", 0, 100, ir.intensity, yaml::Need::required));
      w.ir_sources.push_back(ir);
    }
  }
  FABMARK_TRY(f.number("ir_ambient", 0, 10, w.ir_ambient));
  FABMARK_TRY(f.number("ir_background", 0, 10, w.ir_background));
  FABMARK_TRY(f.number("ir_exposure_gain", 0.01, 100, w.ir_exposure_gain));
  FABMARK_TRY(f.number("frame_rate_hz", 1, 1000, w.frame_rate_hz));
  if (f.has("ir_sensor")) FABMARK_TRY(read_sensor(f.child("ir_sensor"), w.ir_sensor));
  if (f.has("rgb_sensor")) FABMARK_TRY(read_sensor(f.child("rgb_sensor"), w.rgb_sensor));
  if (f.has("vignetting")) FABMARK_TRY(read_vignetting(f.child("vignetting"), w.vignetting));
  if (f.has("gloss")) FABMARK_TRY(read_gloss(f.child("gloss"), w.gloss));
  if (f.has("print")) FABMARK_TRY(read_print(f.child("print"), w.print));
  FABMARK_TRY(f.number("ir_exposure_ms", 0, 100, w.ir_exposure_ms));
  if (f.has("radiometry")) {
    const yaml::Fields rad = f.child("radiometry");
    FABMARK_TRY(
        rad.only_keys({"V", "E", "reference_distance_mm", "projector_psf_sigma_px", "projector_gamma",
                       "projector_black", "projector_aperture_mm", "projector_focus_mm", "ambient_sky_fraction"}));
    cv::Mat v, e;
    FABMARK_TRY(rad.matrix("V", 3, 3, v));
    FABMARK_TRY(rad.matrix("E", 3, 1, e));
    w.radiometry.V = to_matrix3(v);
    w.radiometry.E = to_vector3(e);
    FABMARK_TRY(rad.number("reference_distance_mm", 1, 1e5, w.radiometry.reference_distance_mm));
    FABMARK_TRY(rad.number("projector_psf_sigma_px", 0, 10, w.radiometry.projector_psf_sigma_px));
    FABMARK_TRY(rad.number("projector_gamma", 0.2, 5, w.radiometry.projector_gamma));
    FABMARK_TRY(rad.number("projector_black", 0, 0.5, w.radiometry.projector_black));
    FABMARK_TRY(rad.number("projector_aperture_mm", 0, 200, w.radiometry.projector_aperture_mm));
    FABMARK_TRY(rad.number("projector_focus_mm", 0, 1e5, w.radiometry.projector_focus_mm));
    FABMARK_TRY(rad.number("ambient_sky_fraction", 0, 1, w.radiometry.ambient_sky_fraction));
    if (std::abs(w.radiometry.V.determinant()) < 1e-9)
      return rad.error(ErrorCode::invalid_argument, "V", "the colour-mixing matrix is singular");
  }
  return Status::ok();
}

void write_virtual(cv::FileStorage& fs, const VirtualWorld& w) {
  fs << "virtual"
     << "{";
  fs << "ir_left"
     << "{";
  write_intrinsics(fs, w.ir.left, true);
  fs << "}";
  fs << "ir_right"
     << "{";
  write_intrinsics(fs, w.ir.right, true);
  write_pose(fs, w.ir.right_from_left);
  fs << "}";
  fs << "rgb"
     << "{";
  write_intrinsics(fs, w.rgb, true);
  write_pose(fs, w.rgb_from_left);
  fs << "}";
  fs << "projector"
     << "{";
  write_intrinsics(fs, w.projector, false);
  fs << "}";
  fs << "ir_sources"
     << "[";
  for (const auto& s : w.ir_sources)
    fs << "{"
       << "position" << to_mat(s.position_left) << "intensity" << s.intensity << "}";
  fs << "]";
  fs << "ir_ambient" << w.ir_ambient << "ir_background" << w.ir_background << "ir_exposure_gain" << w.ir_exposure_gain
     << "frame_rate_hz" << w.frame_rate_hz << "working_centre" << to_mat(w.working_centre_left);
  write_sensor(fs, "ir_sensor", w.ir_sensor);
  write_sensor(fs, "rgb_sensor", w.rgb_sensor);
  fs << "radiometry"
     << "{"
     << "V" << to_mat(w.radiometry.V) << "E" << to_mat(w.radiometry.E) << "reference_distance_mm"
     << w.radiometry.reference_distance_mm << "projector_psf_sigma_px" << w.radiometry.projector_psf_sigma_px
     << "projector_gamma" << w.radiometry.projector_gamma << "projector_black" << w.radiometry.projector_black
     << "projector_aperture_mm" << w.radiometry.projector_aperture_mm << "projector_focus_mm"
     << w.radiometry.projector_focus_mm << "ambient_sky_fraction" << w.radiometry.ambient_sky_fraction << "}";
  fs << "vignetting"
     << "{"
     << "projector" << w.vignetting.projector << "rgb" << w.vignetting.rgb << "ir" << w.vignetting.ir << "}";
  fs << "gloss"
     << "{"
     << "fresnel_f0" << w.gloss.fresnel_f0 << "exponent" << w.gloss.exponent << "}";
  fs << "print"
     << "{"
     << "dot_gain" << w.print.dot_gain << "ink_density_rgb" << to_mat(w.print.ink_density_rgb) << "edge_blur_s"
     << w.print.edge_blur_s << "}";
  fs << "ir_exposure_ms" << w.ir_exposure_ms;
  fs << "}";
}

}  // namespace fabmark::rig::io
