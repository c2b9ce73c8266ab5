// SPDX-License-Identifier: MIT
// `fabmark eval calibration`: `fabmark calibrate rig` run on the virtual rig,
// and what it measured scored against the world's truth (issue #15's targets):
// each camera's intrinsics, the baseline and the pair's rotation, the projector's
// intrinsics and pose, the pixel map, V and E; then the appliance run on the
// calibrated file and on the perfect file, with its pose error and where its
// cross-hairs land on the object. With `--calibrated FILE` it scores a file that
// `fabmark calibrate rig` wrote earlier on the virtual rig (the world it carries in
// its `virtual:` section) instead of calibrating again.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/rig_calibration_run.hpp"
#include "app/cli/rig_option.hpp"
#include "app/compensation/calibration_files.hpp"
#include "app/eval/virtual_appliance.hpp"
#include "app/sim/board_scene.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark eval calibration [--json] [--views N] [--projector-poses N] [--seconds S] [--out DIR]\n"
               "                                [--seed N] [--rig RIG.yaml] [--force]\n"
               "       fabmark eval calibration --calibrated FILE [--json] [--seconds S] [--seed N]\n"
               "  Calibrates the virtual rig (fabmark calibrate rig) into DIR and scores it against the world's\n"
               "  truth; then runs the appliance S seconds on the calibrated and on the perfect file.\n"
               "  --calibrated: scores FILE, which fabmark calibrate rig wrote on the virtual rig, against the\n"
               "  world of its virtual: section, without calibrating again.\n");
  return 2;
}

struct CameraScore {
  double rms_px = 0, fx_pct = 0, fy_pct = 0, cx_px = 0, cy_px = 0;
};

CameraScore score(const rig::CameraBlock& b, const geometry::PinholeCamera& truth) {
  const auto& c = b.camera;
  return {b.rms, 100 * (c.fx - truth.fx) / truth.fx, 100 * (c.fy - truth.fy) / truth.fy, c.cx - truth.cx,
          c.cy - truth.cy};
}

double degrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return geometry::RigidTransform{a, {}}.rotation_angle_to({b, {}}) * 180 / M_PI;
}

struct ApplianceScore {
  double pose_mm = -1, misregistration_mm = -1, misregistration_px = -1, tracked = 0;
  // The cross-hairs when shown (the vblank), without and with the loop's prediction.
  double photon_mm = -1, photon_predicted_mm = -1;
};

double mean_of(const std::vector<float>& v, std::size_t* n = nullptr) {
  double sum = 0;
  std::size_t k = 0;
  for (float x : v) {
    if (x < 0) continue;
    sum += x;
    ++k;
  }
  if (n) *n = k;
  return k ? sum / static_cast<double>(k) : -1;
}

Result<ApplianceScore> run_appliance(const rig::RigFile& file, const std::string& name, double seconds,
                                     std::uint64_t seed) {
  eval::VirtualApplianceOptions o;
  o.rig = file;
  o.rig_name = name;
  o.seconds = seconds;
  o.seed = seed;
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = rig::virtual_world(file).frame_rate_hz;
  config.realtime = false;
  auto v = eval::VirtualAppliance::create(o, config);
  if (!v) return v.status();
  const rig::VirtualWorld& w = (*v)->world();
  const rig::ApplianceCalibration& cal = (*v)->calibration();
  (*v)->probe().score_projection_with(
      {cal.projector, cal.projector_from_left, w.projector, w.rgb_from_left, w.rgb, w.rgb_from_left});
  // At least `seconds` of frames and at least kMinPairs IR pairs scored: the virtual
  // rig renders on this machine's CPU, and a loaded machine renders fewer pairs in a
  // second than the means need (a minute at most, then what there is).
  constexpr std::size_t kMinPairs = 20;
  std::atomic<bool> stop{false};
  Status ran = Status::ok();
  std::atomic<bool> done{false};
  std::thread loop([&] {
    ran = (*v)->appliance().run(stop);
    done = true;
  });
  const auto frames = static_cast<std::uint64_t>(seconds * config.frame_rate_hz);
  const MonoNs started = monotonic_now_ns();
  while (!done && !((*v)->appliance().progress() >= frames && (*v)->probe().count() >= kMinPairs) &&
         monotonic_now_ns() - started < 60'000'000'000) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop = true;
  loop.join();
  FABMARK_TRY(ran);
  ApplianceScore s;
  std::size_t tracked = 0;
  const auto errors = (*v)->probe().errors();
  s.pose_mm = mean_of(errors, &tracked);
  s.tracked = errors.empty() ? 0 : static_cast<double>(tracked) / static_cast<double>(errors.size());
  s.misregistration_mm = mean_of((*v)->probe().misregistration_mm());
  s.misregistration_px = mean_of((*v)->probe().misregistration_px());
  s.photon_mm = mean_of((*v)->photon().photon_mm());
  s.photon_predicted_mm = mean_of((*v)->photon().photon_predicted_mm());
  return s;
}

// What calibration measured and the eval scores: the rig file, and what it
// implies or was measured beside it.
struct Measured {
  std::string path;
  rig::RigFile file;
  geometry::RigidTransform projector_from_left;  // the projector's pose
  compensation::PixelMap map;                    // RGB-camera pixel -> projector pixel
  double distance_mm = 0;                        // the white surface from the RGB camera
  int views = 0, projector_poses = -1;           // -1: not known (a file)
  double seconds = -1;                           // the calibration's wall time; -1: not known
};

// A file `fabmark calibrate rig` wrote on the virtual rig, complete: the world it
// was calibrated on (its `virtual:` section), every camera, the projector with
// its pixel map, the radiometry.
Result<Measured> read_calibrated(const std::string& path) {
  auto file = rig::read_rig_file(path);
  if (!file) return file.status();
  if (!file->virtual_world)
    return Status::error(
        ErrorCode::invalid_argument,
        "%s has no virtual: section: only a file calibrated on the virtual rig can be scored against a truth",
        path.c_str());
  if (!file->ir_left || !file->ir_right || !file->rgb || !file->projector || file->projector->pixel_map.empty() ||
      !file->radiometry)
    return Status::error(
        ErrorCode::invalid_argument,
        "%s was not calibrated to the end (cameras, projector with its pixel map, radiometry): run fabmark "
        "calibrate rig again",
        path.c_str());
  Measured m;
  m.path = path;
  // A coaxial projector shares the RGB camera's centre and axis: that is the pose
  // the file gives it.
  m.projector_from_left =
      file->projector->model == rig::ProjectorModel::coaxial ? file->rgb->from_ir_left : file->projector->from_ir_left;
  auto map = compensation::read_pixel_map(rig::rig_relative_path(*file, file->projector->pixel_map));
  if (!map) {
    Status failed = map.status();
    return failed.prefix("%s: projector.pixel_map: ", path.c_str());
  }
  m.map = std::move(*map);
  m.distance_mm = file->radiometry->reference_distance_mm;
  m.views = file->ir_left->views;
  m.file = std::move(*file);
  return m;
}

const char* verdict(bool met) { return met ? "met" : "MISSED"; }

}  // namespace

int cmd_eval_calibration(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "help", "force"});
  if (!args) std::fprintf(stderr, "fabmark eval calibration: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (args->has("help")) return usage(), 0;
  if (Status s = args->reject_unknown({"json", "views", "projector-poses", "projector-model", "board", "square",
                                       "seconds", "out", "seed", "rig", "help", "force", "calibrated"});
      !s)
    return std::fprintf(stderr, "fabmark eval calibration: %s\n", s.c_str()), usage();
  const auto fail = [](const Status& s) {
    std::fprintf(stderr, "fabmark eval calibration: %s\n", s.c_str());
    return 1;
  };
  auto seconds = args->number("seconds", 4, 0.5, 600);
  auto seed = args->integer("seed", 1, 0, 1LL << 40);
  for (const Status& s : {seconds.status(), seed.status()}) {
    if (!s) return fail(s);
  }
  Result<Measured> measured = Status::error(ErrorCode::internal, "nothing measured");
  std::optional<rig::VirtualWorld> world;
  if (args->has("calibrated")) {
    // The file holds the world it was calibrated on and was calibrated already:
    // the options that choose a world or drive a calibration have no say here.
    for (const char* flag : {"views", "projector-poses", "projector-model", "board", "square", "out", "rig", "force"})
      if (args->has(flag))
        return fail(Status::error(ErrorCode::invalid_argument,
                                  "--%s has no effect with --calibrated (the file was calibrated already, on the "
                                  "world of its virtual: section)",
                                  flag));
    measured = read_calibrated(args->get("calibrated", ""));
    if (!measured)
      return fail(measured.status().code() == ErrorCode::invalid_argument
                      ? measured.status()
                      : Status(measured.status()).prefix("--calibrated: "));
    world = rig::virtual_world(measured->file);
  } else {
    RigCalibrationRun run;
    if (Status s = parse_rig_calibration(*args, run); !s) return fail(s);
    auto chosen = virtual_world_option(*args);
    if (!chosen) return fail(chosen.status());
    world = *chosen;
    const std::string out = args->get("out", "eval-calibration");
    if (Status s = prepare_report_folder(out, args->has("force")); !s) return fail(s.prefix("--out: "));
    std::error_code ec;
    run.options.report_dir = out + "/report";
    std::filesystem::create_directories(run.options.report_dir, ec);
    const std::string path = out + "/rig.yaml";
    auto report = calibrate_virtual_rig(*world, run, 10.0, static_cast<std::uint64_t>(*seed), path);
    if (!report) return fail(report.status());
    // Scored from the file it wrote, as a file given with --calibrated is; only the
    // projector's pose is the one fitted to the board poses (a coaxial file implies
    // the RGB camera's).
    measured = read_calibrated(path);
    if (!measured) return fail(measured.status());
    measured->projector_from_left = report->projector.from_ir_left;
    measured->projector_poses = run.options.projector_poses;
    measured->seconds = report->seconds;
  }
  const rig::RigFile* file = &measured->file;
  const std::string& path = measured->path;
  const rig::VirtualWorld& w = *world;

  const CameraScore left = score(*file->ir_left, w.ir.left), right = score(*file->ir_right, w.ir.right),
                    rgb = score(*file->rgb, w.rgb);
  const double true_baseline = w.ir.right_from_left.t.norm();
  const double baseline_pct = 100 * (file->ir_right->from_ir_left.t.norm() - true_baseline) / true_baseline;
  const double rotation_deg = degrees(file->ir_right->from_ir_left.R, w.ir.right_from_left.R);
  const double rgb_rotation_deg = degrees(file->rgb->from_ir_left.R, w.rgb_from_left.R);
  const double rgb_position_mm =
      (file->rgb->from_ir_left.inverse().t - w.rgb_from_left.inverse().t).norm();  // optical centres in IR-left
  const rig::ProjectorBlock& p = *file->projector;
  const geometry::PinholeCamera& pt = w.projector;
  const double pfx = 100 * (p.camera.fx - pt.fx) / pt.fx, pfy = 100 * (p.camera.fy - pt.fy) / pt.fy;
  const double pcx = p.camera.cx - pt.cx, pcy = p.camera.cy - pt.cy;
  // The virtual projector is coaxial with the RGB camera: its truth pose is the RGB camera's.
  const double p_rotation_deg = degrees(measured->projector_from_left.R, w.rgb_from_left.R);
  const double p_position_mm = (measured->projector_from_left.inverse().t - w.rgb_from_left.inverse().t).norm();
  // Pixel map: each decoded camera pixel's projector pixel against where the true
  // (coaxial) projector's ray through that camera pixel lands.
  const auto& map = measured->map;
  std::vector<double> map_errors;
  for (int y = 0; y < map.camera_height; ++y) {
    for (int x = 0; x < map.camera_width; ++x) {
      const std::int32_t code = map.projector_of_camera[static_cast<std::size_t>(y) * map.camera_width + x];
      if (code < 0) continue;
      const auto ray = w.rgb.ray(Eigen::Vector2d(x, y));
      const auto q = ray ? w.projector.project(*ray) : std::nullopt;
      if (!q) continue;
      map_errors.push_back((Eigen::Vector2d(code % map.projector_width, code / map.projector_width) - *q).norm());
    }
  }
  double map_mean = 0;
  for (double e : map_errors) map_mean += e;
  map_mean = map_errors.empty() ? -1 : map_mean / static_cast<double>(map_errors.size());
  std::sort(map_errors.begin(), map_errors.end());
  const double map_p95 = map_errors.empty() ? -1 : map_errors[map_errors.size() * 95 / 100];
  // V and E hold relative to the white surface (paper: A = 1 there); the virtual
  // surface reflects 0.9 (sim::BoardScene), so the truth they estimate is 0.9 V, 0.9 E.
  const double surface = sim::BoardScene{}.wall_albedo;
  const Eigen::Matrix3d v_truth = surface * w.radiometry.V;
  const Eigen::Vector3d e_truth = surface * w.radiometry.E;
  const double v_error_pct = 100 * (file->radiometry->V - v_truth).norm() / v_truth.norm();
  const double e_error = (file->radiometry->E - e_truth).cwiseAbs().maxCoeff();
  const double distance_error_mm = measured->distance_mm - w.radiometry.reference_distance_mm;

  std::fprintf(stderr, "running the appliance %.0f s on the calibrated file, then on the perfect one\n", *seconds);
  auto calibrated = run_appliance(*file, path, *seconds, static_cast<std::uint64_t>(*seed));
  if (!calibrated) return fail(calibrated.status());
  auto perfect =
      run_appliance(rig::perfect_rig_file(w), "perfect calibration", *seconds, static_cast<std::uint64_t>(*seed));
  if (!perfect) return fail(perfect.status());

  const double worst_rms = std::max({left.rms_px, right.rms_px, rgb.rms_px});
  if (args->has("json")) {
    char calibration_seconds[32] = "null";
    if (measured->seconds >= 0)
      std::snprintf(calibration_seconds, sizeof calibration_seconds, "%.1f", measured->seconds);
    const auto cam = [](const char* name, const CameraScore& c, bool comma) {
      std::printf(
          "\"%s\": {\"rms_px\": %.4f, \"fx_error_pct\": %.4f, \"fy_error_pct\": %.4f, \"cx_error_px\": %.3f, "
          "\"cy_error_px\": %.3f}%s",
          name, c.rms_px, c.fx_pct, c.fy_pct, c.cx_px, c.cy_px, comma ? ", " : "");
    };
    std::printf("{\"cameras\": {");
    cam("ir_left", left, true);
    cam("ir_right", right, true);
    cam("rgb", rgb, false);
    std::printf(
        "}, \"views\": %d, \"baseline_error_pct\": %.4f, \"rotation_error_deg\": %.4f, "
        "\"rgb_rotation_error_deg\": %.4f, \"rgb_position_error_mm\": %.3f, \"projector\": {\"model\": \"%s\", "
        "\"reprojection_px\": %.4f, \"fx_error_pct\": %.4f, \"fy_error_pct\": %.4f, \"cx_error_px\": %.3f, "
        "\"cy_error_px\": %.3f, \"rotation_error_deg\": %.4f, \"position_error_mm\": %.3f, \"map_error_px\": "
        "%.4f, \"map_error_p95_px\": %.4f}, \"radiometry\": {\"V_error_pct\": %.3f, \"E_error\": %.5f, "
        "\"distance_error_mm\": %.3f}, \"pose_error_mm\": {\"calibrated\": %.4f, \"perfect\": %.4f}, "
        "\"misregistration_mm\": {\"calibrated\": %.4f, \"perfect\": %.4f}, \"misregistration_rgb_px\": "
        "{\"calibrated\": %.4f, \"perfect\": %.4f}, \"misregistration_shown_mm\": {\"calibrated\": %.4f, "
        "\"perfect\": %.4f}, \"misregistration_shown_predicted_mm\": {\"calibrated\": %.4f, \"perfect\": %.4f}, "
        "\"seconds\": %s}\n",
        measured->views, baseline_pct, rotation_deg, rgb_rotation_deg, rgb_position_mm,
        p.model == rig::ProjectorModel::coaxial ? "coaxial" : "pinhole", p.rms, pfx, pfy, pcx, pcy, p_rotation_deg,
        p_position_mm, map_mean, map_p95, v_error_pct, e_error, distance_error_mm, calibrated->pose_mm,
        perfect->pose_mm, calibrated->misregistration_mm, perfect->misregistration_mm, calibrated->misregistration_px,
        perfect->misregistration_px, calibrated->photon_mm, perfect->photon_mm, calibrated->photon_predicted_mm,
        perfect->photon_predicted_mm, calibration_seconds);
    return 0;
  }
  if (measured->seconds < 0) {
    std::printf("calibration of the virtual rig in %s: %d views\n", path.c_str(), measured->views);
  } else {
    std::printf("calibration of the virtual rig: %d views, %d projector poses, %.0f s (%s)\n", measured->views,
                measured->projector_poses, measured->seconds, path.c_str());
  }
  std::printf("%-10s %9s %9s %9s %9s %9s\n", "camera", "rms px", "fx %", "fy %", "cx px", "cy px");
  for (const auto& [name, c] : {std::pair{"ir_left", left}, {"ir_right", right}, {"rgb", rgb}})
    std::printf("%-10s %9.3f %+9.3f %+9.3f %+9.2f %+9.2f\n", name, c.rms_px, c.fx_pct, c.fy_pct, c.cx_px, c.cy_px);
  std::printf("IR pair    baseline %+.3f %%, rotation %.4f deg; RGB camera rotation %.4f deg, centre %.2f mm off\n",
              baseline_pct, rotation_deg, rgb_rotation_deg, rgb_position_mm);
  std::printf(
      "projector  %s, reprojection %.3f px, fx %+.3f %% fy %+.3f %% cx %+.2f cy %+.2f px, rotation %.4f deg, "
      "centre %.2f mm off\n",
      p.model == rig::ProjectorModel::coaxial ? "coaxial" : "pinhole", p.rms, pfx, pfy, pcx, pcy, p_rotation_deg,
      p_position_mm);
  std::printf("pixel map  %.3f px mean, %.3f px p95 (projector px) over %zu camera pixels\n", map_mean, map_p95,
              map_errors.size());
  std::printf("radiometry V %.2f %% off, E %.4f off (of full scale), surface distance %+.2f mm\n", v_error_pct, e_error,
              distance_error_mm);
  std::printf(
      "appliance  pose error %.3f mm (perfect file %.3f), cross-hair %.3f mm on the object / %.2f px in the "
      "RGB camera (perfect %.3f mm / %.2f px), tracked %.0f %% / %.0f %%\n",
      calibrated->pose_mm, perfect->pose_mm, calibrated->misregistration_mm, calibrated->misregistration_px,
      perfect->misregistration_mm, perfect->misregistration_px, 100 * calibrated->tracked, 100 * perfect->tracked);
  std::printf("           when shown (the vblank): %.3f mm, predicted to it %.3f mm (perfect file %.3f / %.3f mm)\n",
              calibrated->photon_mm, calibrated->photon_predicted_mm, perfect->photon_mm, perfect->photon_predicted_mm);
  std::printf(
      "targets    camera rms <= 0.3 px: %.3f %s; baseline within 0.2 %%: %+.3f %s; projector <= 0.6 px: "
      "%.3f %s; misregistration <= 1 mm: %.3f %s\n",
      worst_rms, verdict(worst_rms <= 0.3), baseline_pct, verdict(std::abs(baseline_pct) <= 0.2), p.rms,
      verdict(p.rms <= 0.6), calibrated->misregistration_mm,
      verdict(calibrated->misregistration_mm >= 0 && calibrated->misregistration_mm <= 1.0));
  return 0;
}

}  // namespace fabmark::cli
