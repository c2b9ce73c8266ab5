// SPDX-License-Identifier: MIT
// `fabmark calibrate rig`: the whole rig calibrated on the rig through the HAL
// (app/cli/rig_calibration_run.hpp): the real devices when the rig file has a
// `devices:` section, the virtual rig otherwise.
#include <cstdio>
#include <filesystem>
#include <string>

#include "app/cli/args.hpp"
#include "app/cli/board_option.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/hardware_rig.hpp"
#include "app/cli/json_text.hpp"
#include "app/cli/rig_calibration_run.hpp"
#include "app/cli/rig_option.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark calibrate rig [--rig RIG.yaml] -o OUT.yaml [--board 9x7] [--square MM] [--views N]\n"
               "                             [--projector-poses N] [--projector-model auto|coaxial|pinhole]\n"
               "                             [--report DIR] [--seed N] [--json]\n"
               "  Calibrates the cameras (chessboard held by a person), the projector (Gray code on the board)\n"
               "  and the radiometry (white surface) through the rig's devices: the real ones when RIG.yaml has\n"
               "  a devices: section, else the virtual rig (its world from RIG.yaml's virtual: section, or the\n"
               "  built-in one). OUT.yaml is written after each step; OUT.pixel_map.bin and\n"
               "  OUT.colour_mixing.bin beside it.\n"
               "       fabmark calibrate rig --cached\n"
               "  Calibrates the built-in virtual rig into the cache (what fabmark run uses without --rig) if it\n"
               "  is not there yet, and prints the rig file's path.\n");
  return 2;
}

void print_camera(const char* name, const pipeline::CameraResult& c) {
  std::printf(
      "%-9s %4dx%-4d fx %8.2f fy %8.2f cx %7.2f cy %7.2f k1 %+.4f  views %2d  coverage %3.0f%%  rms %.3f px "
      "(own Zhang %.3f)\n",
      name, c.camera.width, c.camera.height, c.camera.fx, c.camera.fy, c.camera.cx, c.camera.cy, c.camera.distortion.k1,
      c.views, 100 * c.coverage, c.rms_px, c.zhang_rms_px);
}

}  // namespace

Status parse_rig_calibration(const Args& args, RigCalibrationRun& run) {
  auto board = parse_board(args.get("board", "9x7"));
  if (!board) return board.status();
  run.options.board = *board;
  auto square = args.number("square", 20, 1, 500);
  auto views = args.integer("views", 12, 4, 200);
  auto poses = args.integer("projector-poses", 4, 3, 20);
  for (const Status& s : {square.status(), views.status(), poses.status()}) {
    if (!s) return s;
  }
  run.options.square_mm = *square;
  run.options.views = static_cast<int>(*views);
  run.options.projector_poses = static_cast<int>(*poses);
  const std::string model = args.get("projector-model", "auto");
  if (model == "auto") {
    run.projector = ProjectorChoice::automatic;
  } else if (model == "coaxial") {
    run.projector = ProjectorChoice::coaxial;
  } else if (model == "pinhole") {
    run.projector = ProjectorChoice::pinhole;
  } else {
    return Status::error(ErrorCode::invalid_argument,
                         "--projector-model %s: expected auto, coaxial (a beam splitter) or pinhole", model.c_str());
  }
  return Status::ok();
}

int cmd_calibrate_rig(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "help", "cached"});
  if (!args) return std::fprintf(stderr, "fabmark calibrate rig: %s\n", args.status().c_str()), usage();
  if (args->has("help")) return usage(), 0;
  if (Status s = args->reject_unknown({"rig", "output", "board", "square", "views", "projector-poses",
                                       "projector-model", "report", "seed", "json", "help", "cached"});
      !s)
    return std::fprintf(stderr, "fabmark calibrate rig: %s\n", s.c_str()), usage();
  if (args->has("cached")) {
    // What `fabmark run` uses without --rig: the built-in virtual rig, calibrated
    // once into the cache (rig_calibration_run.hpp); prints the rig file's path.
    auto path = cached_virtual_calibration(rig::VirtualWorld::paper_default(), default_cache_dir(), true);
    if (!path) return std::fprintf(stderr, "fabmark calibrate rig: %s\n", path.status().c_str()), 1;
    std::printf("%s\n", path->c_str());
    return 0;
  }
  std::string output = args->get("output", "");
  const auto& pos = args->positional();
  if (pos.size() == 2 && pos[0] == "-o" && output.empty()) {
    output = pos[1];
  } else if (!pos.empty()) {
    return std::fprintf(stderr, "fabmark calibrate rig: unexpected argument '%s'\n", pos[0].c_str()), usage();
  }
  if (output.empty()) return std::fprintf(stderr, "fabmark calibrate rig: -o OUT.yaml is required\n"), usage();
  const auto fail = [](const Status& s) {
    std::fprintf(stderr, "fabmark calibrate rig: %s\n", s.c_str());
    return 1;
  };
  // Calibration takes minutes: an output that cannot be written is said first.
  if (Status s = check_output_file(output); !s) return fail(s);
  RigCalibrationRun run;
  auto seed = args->integer("seed", 1, 0, 1LL << 40);
  if (!seed) return fail(seed.status());
  if (Status s = parse_rig_calibration(*args, run); !s) return fail(s);
  run.options.report_dir = args->get("report", "");
  if (!run.options.report_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(run.options.report_dir, ec);
    if (ec)
      return fail(
          Status::error(ErrorCode::io_error, "--report %s: %s", run.options.report_dir.c_str(), ec.message().c_str()));
  }
  auto base = rig_file_option(*args);
  if (!base) return fail(base.status());

  Result<RigCalibrationReport> report = Status::error(ErrorCode::internal, "not run");
  const bool hardware = base->devices.has_value();
  if (hardware) {
    HardwareRigNeeds needs;
    needs.rgb = true;
    auto hw = HardwareRig::open_real(*base->devices, args->get("rig", ""), needs);
    if (!hw) return fail(hw.status());
    std::fprintf(stderr, "%s", (*hw)->summary().c_str());
    report = calibrate_rig_from_terminal((*hw)->rig(), run, *base, output);
  } else {
    report = calibrate_virtual_rig(rig::virtual_world(*base), run, 10.0, static_cast<std::uint64_t>(*seed), output);
  }
  if (!report) return fail(report.status());
  const auto& r = *report;
  if (args->has("json")) {
    const auto cam = [](const char* name, const pipeline::CameraResult& c, bool comma) {
      std::printf(
          "\"%s\": {\"rms_px\": %.4f, \"views\": %d, \"coverage\": %.3f, \"fx\": %.4f, \"fy\": %.4f, \"cx\": %.4f, "
          "\"cy\": %.4f}%s",
          name, c.rms_px, c.views, c.coverage, c.camera.fx, c.camera.fy, c.camera.cx, c.camera.cy, comma ? ", " : "");
    };
    std::printf("{\"rig\": \"%s\", \"devices\": \"%s\", \"cameras\": {", json_escape(output).c_str(),
                hardware ? "hardware" : "virtual");
    cam("ir_left", r.cameras.ir_left, true);
    cam("ir_right", r.cameras.ir_right, true);
    cam("rgb", r.cameras.rgb, false);
    std::printf(
        "}, \"stereo_rms_px\": %.4f, \"joint_rms_px\": %.4f, \"baseline_mm\": %.4f, \"projector\": {\"model\": "
        "\"%s\", \"reprojection_px\": %.4f, \"stereo_rms_px\": %.4f, \"centre_offset_mm\": %.3f, "
        "\"fx\": %.3f, \"fy\": %.3f, \"cx\": %.3f, \"cy\": %.3f}, \"surface\": {\"distance_mm\": %.3f, "
        "\"distance_rgb_mm\": %.3f, \"decoded_fraction\": %.4f, \"level\": %d, \"gamma\": [%.4f, %.4f, %.4f]}, "
        "\"seconds\": %.1f}\n",
        r.cameras.stereo_rms_px, r.cameras.joint_rms_px, r.cameras.ir_right.from_ir_left.t.norm(),
        r.model == rig::ProjectorModel::coaxial ? "coaxial" : "pinhole", r.projector.reprojection_px,
        r.projector.stereo_rms_px, r.projector.optical_centre_offset_mm, r.projector.projector.fx,
        r.projector.projector.fy, r.projector.projector.cx, r.projector.projector.cy, r.surface.distance_mm,
        r.surface.distance_rgb_mm, r.surface.decoded_fraction, r.surface.level, r.surface.gamma(0), r.surface.gamma(1),
        r.surface.gamma(2), r.seconds);
    return 0;
  }
  print_camera("ir_left", r.cameras.ir_left);
  print_camera("ir_right", r.cameras.ir_right);
  print_camera("rgb", r.cameras.rgb);
  std::printf("IR pair   baseline %.2f mm  stereo rms %.3f px; joint refinement of the three: %.3f px; tilts %d/4\n",
              r.cameras.ir_right.from_ir_left.t.norm(), r.cameras.stereo_rms_px, r.cameras.joint_rms_px,
              r.cameras.tilt_directions);
  std::printf(
      "projector %4dx%-4d fx %8.2f fy %8.2f cx %7.2f cy %7.2f  reprojection %.3f px  (pair %.3f px)  "
      "centre %.1f mm from the RGB camera's: %s\n",
      r.projector.projector.width, r.projector.projector.height, r.projector.projector.fx, r.projector.projector.fy,
      r.projector.projector.cx, r.projector.projector.cy, r.projector.reprojection_px, r.projector.stereo_rms_px,
      r.projector.optical_centre_offset_mm, r.model == rig::ProjectorModel::coaxial ? "coaxial" : "pinhole");
  if (r.coaxial_rms_px >= 0)
    std::printf("          coaxial: intrinsics from the dense map on the white surface, %.3f px RMS against it\n",
                r.coaxial_rms_px);
  std::printf("decoded   ");
  for (double f : r.projector.decoded_fraction) std::printf(" %.0f%%", 100 * f);
  std::printf(" of the board per pose; %.0f%% of the image on the white surface\n", 100 * r.surface.decoded_fraction);
  std::printf(
      "surface   %.1f mm from the RGB camera by IR stereo (%.1f mm by the RGB camera's board pose); V, E at "
      "level %d on %zu pixels\n",
      r.surface.distance_mm, r.surface.distance_rgb_mm, r.surface.level, r.surface.mixing.valid_pixels());
  std::printf("response  gamma %.3f %.3f %.3f (R, G, B; fit %.4f of the range RMS): the appliance linearises with it\n",
              r.surface.gamma(0), r.surface.gamma(1), r.surface.gamma(2), r.surface.response_rms);
  std::printf("wrote %s in %.0f s\n", output.c_str(), r.seconds);
  return 0;
}

}  // namespace fabmark::cli
