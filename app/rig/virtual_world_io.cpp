// SPDX-License-Identifier: MIT
// The `virtual:` section: the simulator's physics (app/sim/README.md explains each value).
#include <cmath>

#include "app/rig/rig_file_io.hpp"

namespace fabmark::rig::io {
namespace {

using T = yaml::KeyType;

// The `virtual:` section's schema: the reader takes its names and ranges from it,
// and the table in app/sim/README.md is generated from it. Ranges are what the
// simulator renders sensibly, wide of any real rig (app/sim/README.md says where
// each default comes from).
constexpr yaml::Key kKeys[] = {
    {"ir_left", T::map, {}, "the calibration block `ir_left`", "the true IR-left camera: the `<truth camera>` keys"},
    {"ir_right", T::map, {}, "the calibration block `ir_right`", "the true IR-right camera, with `R` and `T`"},
    {"rgb", T::map, {}, "the calibration block `rgb`", "the true RGB camera, with `R` and `T`"},
    {"projector",
     T::map,
     {},
     "the projector block's model",
     "the true projector's intrinsics (no distortion); it shares the RGB camera's centre and axes"},
    {"<truth camera>/image_size", T::matrix, {}, "required", "`[width, height]`"},
    {"<truth camera>/camera_matrix", T::matrix, {}, "required", "`[fx 0 cx; 0 fy cy; 0 0 1]`"},
    {"<truth camera>/distortion_coefficients",
     T::matrix,
     {},
     "required (not for the projector)",
     "OpenCV's k1 k2 p1 p2 k3"},
    {"<truth camera>/R", T::matrix, {}, "required but for `ir_left`", "rotation from IR-left's frame, 3x3"},
    {"<truth camera>/T", T::matrix, {}, "required but for `ir_left`", "translation from IR-left's frame, mm"},
    {"ir_sources",
     T::map_list,
     {},
     "two sources 250 mm either side of the pair, 150 mm up, intensity 0.45",
     "the strobed IR illuminators"},
    {"ir_sources/position", T::matrix, {}, "required", "3x1, mm in IR-left's frame"},
    {"ir_sources/intensity",
     T::number,
     {0, 100},
     "required",
     "irradiance at 500 mm on a surface facing the source, in full scale per unit albedo"},
    {"ir_ambient", T::number, {0, 10}, "0.03", "IR with the strobe off (uniform), full scale per unit albedo"},
    {"ir_background", T::number, {0, 10}, "0.02", "the level of IR pixels that see no object"},
    {"ir_exposure_gain", T::number, {0.01, 100}, "1", "the IR cameras' exposure gain"},
    {"frame_rate_hz", T::number, {1, 1000}, "60", "the cameras' and the projector's rate, Hz"},
    {"working_centre", T::matrix, {}, "(0, 0, 500)", "the working volume's centre, 3x1 mm in IR-left's frame"},
    {"ir_sensor", T::map, {}, "8 bits, read 0.8, shot 0.04, blur 0.6", "the IR cameras' sensor: the `<sensor>` keys"},
    {"rgb_sensor", T::map, {}, "8 bits, read 0.6, shot 0.03, blur 0.5", "the RGB camera's sensor"},
    {"<sensor>/bits", T::integer, {8, 10}, "8", "quantisation: 8 or 10 bits"},
    {"<sensor>/read_noise", T::number, {0, 100}, "0.8 (IR), 0.6 (RGB)", "read noise SD, output levels"},
    {"<sensor>/shot_noise", T::number, {0, 10}, "0.04 (IR), 0.03 (RGB)", "photon noise: SD = shot_noise sqrt(level)"},
    {"<sensor>/blur_sigma_px", T::number, {0, 10}, "0.6 (IR), 0.5 (RGB)", "optical blur, a Gaussian PSF's sigma, px"},
    {"radiometry", T::map, {}, "the paper rig's", "paper eq. (1), C = A (V P + E), and the projector's optics"},
    {"radiometry/V",
     T::matrix,
     {},
     "required in the block",
     "colour mixing, camera RGB from projector RGB, 3x3 (not singular)"},
    {"radiometry/E", T::matrix, {}, "required in the block", "environment light, camera RGB, 3x1"},
    {"radiometry/reference_distance_mm",
     T::number,
     {1, 1e5},
     "1000",
     "the calibration distance: the projector's light scales with (reference / d)^2"},
    {"radiometry/projector_psf_sigma_px", T::number, {0, 10}, "0.7", "the projector lens's own blur, px"},
    {"radiometry/projector_gamma", T::number, {0.2, 5}, "2.2", "the projector emits black + (1 - black)(v/255)^gamma"},
    {"radiometry/projector_black", T::number, {0, 0.5}, "0.003", "the projector's black, a share of its white"},
    {"radiometry/projector_aperture_mm", T::number, {0, 200}, "10", "the projection lens's aperture: its defocus"},
    {"radiometry/projector_focus_mm",
     T::number,
     {0, 1e5},
     "0 (= `reference_distance_mm`)",
     "the distance the projector is focused at"},
    {"radiometry/ambient_sky_fraction",
     T::number,
     {0, 1},
     "0.5",
     "the share of the room light E coming from the ceiling (the hemisphere law)"},
    {"vignetting", T::map, {}, "1, 1, 1", "each lens's natural vignetting, the cos^4 law's strength"},
    {"vignetting/projector", T::number, {0, 4}, "1", "the projector's"},
    {"vignetting/rgb", T::number, {0, 4}, "1", "the RGB camera's"},
    {"vignetting/ir", T::number, {0, 4}, "1", "the IR cameras'"},
    {"gloss", T::map, {}, "PLA's", "the printed surface's specular lobe, normalised Blinn-Phong"},
    {"gloss/fresnel_f0", T::number, {0, 1}, "0.035", "reflectance at normal incidence (PLA: n = 1.46)"},
    {"gloss/exponent", T::number, {1, 10000}, "20", "the lobe's exponent (20: rough plastic)"},
    {"print", T::map, {}, "an offset-like printer", "the virtual object's printer (the appliance knows none of it)"},
    {"print/dot_gain", T::number, {0, 0.5}, "0.12", "tone-value increase at the 50 % patch"},
    {"print/ink_density_rgb", T::matrix, {}, "(0.98, 1.00, 1.04)", "ink density per camera channel, 3x1, each 0 to 2"},
    {"print/edge_blur_s", T::number, {0, 0.5}, "0.01", "extra edge blur, a share of the marker's size"},
    {"ir_exposure_ms", T::number, {0, 100}, "2", "the IR exposure the moving object blurs over, ms"},
};

const yaml::Key& key(std::string_view path) { return yaml::key_at(kKeys, path); }

Status read_sensor(const yaml::Fields& f, SensorModel& s) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "<sensor>/")));
  int bits = s.bits;
  FABMARK_TRY(f.integer(key("<sensor>/bits"), bits));
  if (bits != 8 && bits != 10) return f.error(ErrorCode::invalid_argument, "bits", "expected 8 or 10");
  s.bits = bits;
  FABMARK_TRY(f.number(key("<sensor>/read_noise"), s.read_noise));
  FABMARK_TRY(f.number(key("<sensor>/shot_noise"), s.shot_noise));
  FABMARK_TRY(f.number(key("<sensor>/blur_sigma_px"), s.blur_sigma_px));
  return Status::ok();
}

void write_sensor(cv::FileStorage& fs, const char* key, const SensorModel& s) {
  fs << key << "{"
     << "bits" << s.bits << "read_noise" << s.read_noise << "shot_noise" << s.shot_noise << "blur_sigma_px"
     << s.blur_sigma_px << "}";
}

Status read_vignetting(const yaml::Fields& f, Vignetting& v) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "vignetting/")));
  FABMARK_TRY(f.number(key("vignetting/projector"), v.projector));
  FABMARK_TRY(f.number(key("vignetting/rgb"), v.rgb));
  FABMARK_TRY(f.number(key("vignetting/ir"), v.ir));
  return Status::ok();
}

Status read_gloss(const yaml::Fields& f, Gloss& g) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "gloss/")));
  FABMARK_TRY(f.number(key("gloss/fresnel_f0"), g.fresnel_f0));
  FABMARK_TRY(f.number(key("gloss/exponent"), g.exponent));
  return Status::ok();
}

Status read_print(const yaml::Fields& f, markers::PrintModel& p) {
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "print/")));
  FABMARK_TRY(f.number(key("print/dot_gain"), p.dot_gain));
  FABMARK_TRY(f.number(key("print/edge_blur_s"), p.edge_blur_s));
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
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "<truth camera>/")));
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
    FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "")));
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
      FABMARK_TRY(src.only_keys(yaml::keys_under(kKeys, "ir_sources/")));
      IrSource ir;
      cv::Mat p;
      FABMARK_TRY(src.matrix("position", 3, 1, p));
      ir.position_left = to_vector3(p);
      FABMARK_TRY(src.number(key("ir_sources/intensity"), ir.intensity, yaml::Need::required));
      w.ir_sources.push_back(ir);
    }
  }
  FABMARK_TRY(f.number(key("ir_ambient"), w.ir_ambient));
  FABMARK_TRY(f.number(key("ir_background"), w.ir_background));
  FABMARK_TRY(f.number(key("ir_exposure_gain"), w.ir_exposure_gain));
  FABMARK_TRY(f.number(key("frame_rate_hz"), w.frame_rate_hz));
  if (f.has("ir_sensor")) FABMARK_TRY(read_sensor(f.child("ir_sensor"), w.ir_sensor));
  if (f.has("rgb_sensor")) FABMARK_TRY(read_sensor(f.child("rgb_sensor"), w.rgb_sensor));
  if (f.has("vignetting")) FABMARK_TRY(read_vignetting(f.child("vignetting"), w.vignetting));
  if (f.has("gloss")) FABMARK_TRY(read_gloss(f.child("gloss"), w.gloss));
  if (f.has("print")) FABMARK_TRY(read_print(f.child("print"), w.print));
  FABMARK_TRY(f.number(key("ir_exposure_ms"), w.ir_exposure_ms));
  if (f.has("radiometry")) {
    const yaml::Fields rad = f.child("radiometry");
    FABMARK_TRY(rad.only_keys(yaml::keys_under(kKeys, "radiometry/")));
    cv::Mat v, e;
    FABMARK_TRY(rad.matrix("V", 3, 3, v));
    FABMARK_TRY(rad.matrix("E", 3, 1, e));
    w.radiometry.V = to_matrix3(v);
    w.radiometry.E = to_vector3(e);
    FABMARK_TRY(rad.number(key("radiometry/reference_distance_mm"), w.radiometry.reference_distance_mm));
    FABMARK_TRY(rad.number(key("radiometry/projector_psf_sigma_px"), w.radiometry.projector_psf_sigma_px));
    FABMARK_TRY(rad.number(key("radiometry/projector_gamma"), w.radiometry.projector_gamma));
    FABMARK_TRY(rad.number(key("radiometry/projector_black"), w.radiometry.projector_black));
    FABMARK_TRY(rad.number(key("radiometry/projector_aperture_mm"), w.radiometry.projector_aperture_mm));
    FABMARK_TRY(rad.number(key("radiometry/projector_focus_mm"), w.radiometry.projector_focus_mm));
    FABMARK_TRY(rad.number(key("radiometry/ambient_sky_fraction"), w.radiometry.ambient_sky_fraction));
    if (std::abs(w.radiometry.V.determinant()) < 1e-9)
      return rad.error(ErrorCode::invalid_argument, "V", "the colour-mixing matrix is singular");
  }
  return Status::ok();
}

std::span<const yaml::Key> virtual_keys() { return kKeys; }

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

namespace fabmark::rig {
std::span<const yaml::Key> rig_virtual_keys() { return io::virtual_keys(); }
}  // namespace fabmark::rig
