// SPDX-License-Identifier: MIT
// `fabmark calibrate projector`: the camera and the projector from Gray-code
// captures taken with any tool (app/calibration/projector_calibration.hpp). Each
// capture folder holds one board pose: graycode_00.png .. graycode_NN.png in the
// order documented in app/calibration/README.md (column bits most significant
// first, each followed by its inverse, then the row bits, then all white and all
// black).
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/projector_calibration.hpp"
#include "app/calibration/residual_overlay.hpp"
#include "app/cli/args.hpp"
#include "app/cli/board_option.hpp"
#include "app/cli/commands.hpp"
#include "app/compensation/gray_code.hpp"
#include "app/image/image_io.hpp"
#include "app/rig/rig_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark calibrate projector --board WxH --projector WxH [--square S] [--contrast LEVELS]\n"
               "                                   [--rig IN.yaml -o OUT.yaml] [--json] [--report DIR] CAPTURE_DIR...\n"
               "  Each CAPTURE_DIR holds one board pose: graycode_00.png ... the Gray-code patterns and their\n"
               "  inverses (columns, then rows, most significant bit first), then all white, then all black.\n"
               "  Calibrates the camera and the projector (Moreno & Taubin local homographies, Zhang, stereo).\n"
               "  -o needs --rig: a rig file whose rgb block is this camera with its pose; the projector is\n"
               "  written to OUT as a pinhole model posed relative to IR-left.\n");
  return 2;
}

struct Capture {
  std::string name;
  cv::Mat white;
  calibration::BoardCorners corners;
  compensation::PixelMap map;
  double decoded_fraction = 0;  // decoded camera pixels inside the board's outline
  calibration::ProjectorCorners projector;
};

Result<Capture> read_capture(const std::string& dir, const compensation::GrayCodeLayout& layout,
                             calibration::BoardSize board, double contrast,
                             const calibration::LocalHomographyOptions& local) {
  Capture c;
  c.name = std::filesystem::path(dir).filename().string();
  if (c.name.empty()) c.name = dir;
  const int patterns = layout.pattern_count();
  char file[32];
  std::vector<cv::Mat> images;
  for (int i = 0; i < patterns + 2; ++i) {
    std::snprintf(file, sizeof file, "/graycode_%02d.png", i);
    auto im = image::read_image(dir + file);
    if (!im)
      return Status(im.status())
          .prefix("%s: expected %d images graycode_00.png .. graycode_%02d.png (%d patterns, white, black): ",
                  dir.c_str(), patterns + 2, patterns + 1, patterns);
    cv::Mat grey = *im;
    if (grey.channels() == 3) cv::cvtColor(*im, grey, cv::COLOR_BGR2GRAY);
    if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U, 1.0 / 257);
    if (!images.empty() && grey.size() != images[0].size())
      return Status::error(ErrorCode::invalid_argument, "%s%s is %dx%d, graycode_00.png %dx%d", dir.c_str(), file,
                           grey.cols, grey.rows, images[0].cols, images[0].rows);
    images.push_back(grey);
  }
  c.white = images[static_cast<std::size_t>(patterns)];
  const cv::Mat& black = images[static_cast<std::size_t>(patterns) + 1];
  double white_max = 0;
  cv::minMaxLoc(c.white, nullptr, &white_max);
  if (cv::mean(c.white)[0] <= cv::mean(black)[0] + 2)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the white image (graycode_%02d) is no brighter than the black one: the projector did "
                         "not light the board, or the order of the files is not the documented one",
                         dir.c_str(), patterns);
  auto corners = calibration::find_chessboard(c.white, board, {}, dir + "/graycode_" + std::to_string(patterns));
  if (!corners) return corners.status();
  c.corners = std::move(*corners);
  compensation::GrayCodeDecodeOptions opt;
  opt.min_contrast = contrast;
  auto map = compensation::decode_gray_code(layout, std::span<const cv::Mat>(images.data(), patterns), opt);
  if (!map) return Status(map.status()).prefix("%s: ", dir.c_str());
  c.map = std::move(*map);
  c.decoded_fraction = calibration::decoded_fraction_in_board(c.corners, board, c.map);
  auto pc = calibration::corners_in_projector(c.corners, c.map, local, dir);
  if (!pc) {
    return Status(pc.status()).prefix("(decoded %.0f%% of the board) ", 100 * c.decoded_fraction);
  }
  c.projector = std::move(*pc);
  return c;
}

void print_matrix(const char* key, const geometry::PinholeCamera& c, bool comma) {
  const auto& d = c.distortion;
  std::printf(
      "\"%s\": {\"width\": %d, \"height\": %d, \"K\": [%.6f, 0, %.6f, 0, %.6f, %.6f, 0, 0, 1], \"D\": [%.8f, %.8f, "
      "%.8f, %.8f, %.8f]",
      key, c.width, c.height, c.fx, c.cx, c.fy, c.cy, d.k1, d.k2, d.p1, d.p2, d.k3);
  (void)comma;
}

}  // namespace

int cmd_calibrate_projector(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json"});
  if (!args) return std::fprintf(stderr, "fabmark calibrate projector: %s\n", args.status().c_str()), usage();
  if (Status s = args->reject_unknown({"board", "projector", "square", "contrast", "rig", "output", "json", "report"});
      !s)
    return std::fprintf(stderr, "fabmark calibrate projector: %s\n", s.c_str()), usage();
  std::vector<std::string> dirs;
  std::string output = args->get("output", "");
  const auto& pos = args->positional();
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (pos[i] == "-o" && i + 1 < pos.size()) {
      output = pos[++i];
      continue;
    }
    dirs.push_back(pos[i]);
  }
  const auto fail = [](const Status& s, int code) {
    std::fprintf(stderr, "fabmark calibrate projector: %s\n", s.c_str());
    return code;
  };
  if (dirs.empty() || !args->has("board") || !args->has("projector")) return usage();
  auto board = parse_board(args->get("board", ""));
  if (!board) return fail(board.status(), 2);
  int pw = 0, ph = 0;
  char x = 0, extra = 0;
  if (std::sscanf(args->get("projector", "").c_str(), "%d%c%d%c", &pw, &x, &ph, &extra) != 3 || x != 'x' || pw < 16 ||
      ph < 16 || pw > 16384 || ph > 16384)
    return fail(
        Status::error(ErrorCode::invalid_argument, "--projector %s: expected the projector's WxH, e.g. 1024x768",
                      args->get("projector", "").c_str()),
        2);
  auto square = args->number("square", 1, 1e-6, 1e6);
  // 4 grey levels: about 3 standard deviations of the difference of two readings of
  // an 8-bit camera whose noise is ~1 level; below it a bit's sign is noise.
  auto contrast = args->number("contrast", 4, 0.5, 200);
  if (!square) return fail(square.status(), 2);
  if (!contrast) return fail(contrast.status(), 2);
  std::optional<rig::RigFile> rig_in;
  if (!output.empty()) {
    if (!args->has("rig"))
      return fail(Status::error(ErrorCode::invalid_argument,
                                "-o needs --rig IN.yaml: the projector's pose is written relative to IR-left, through "
                                "the rgb block's measured pose (this camera)"),
                  2);
    // Before the captures are decoded, not after.
    if (Status s = check_output_file(output); !s) return fail(s, 1);
    auto r = rig::read_rig_file(args->get("rig", ""));
    if (!r) return fail(r.status(), 1);
    if (!r->rgb || !r->rgb->pose_calibrated)
      return fail(Status::error(ErrorCode::not_found,
                                "%s: no rgb block with a measured pose: calibrate the RGB camera against IR-left first "
                                "(fabmark calibrate --rgb ... --rgb-ir-left ...)",
                                args->get("rig", "").c_str()),
                  1);
    rig_in = std::move(*r);
  }
  const std::string report = args->get("report", "");
  if (!report.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(report, ec);
    if (ec) return fail(Status::error(ErrorCode::io_error, "--report %s: %s", report.c_str(), ec.message().c_str()), 1);
  }

  const auto layout = compensation::GrayCodeLayout::for_projector(pw, ph);
  const calibration::LocalHomographyOptions local;
  std::vector<Capture> captures;
  std::vector<calibration::ProjectorView> views;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    std::fprintf(stderr, "\rdecoding capture %zu/%zu: %s            ", i + 1, dirs.size(), dirs[i].c_str());
    auto c = read_capture(dirs[i], layout, *board, *contrast, local);
    if (!c) {
      std::fprintf(stderr, "\n");
      return fail(c.status(), 1);
    }
    views.push_back({c->corners, c->projector.projector});
    captures.push_back(std::move(*c));
  }
  std::fprintf(stderr, "\n");
  const int cw = captures[0].white.cols, ch = captures[0].white.rows;
  auto cal = calibration::calibrate_projector(views, *board, *square, cw, ch, pw, ph);
  if (!cal) return fail(cal.status(), 1);

  if (!report.empty()) {
    for (std::size_t i = 0; i < captures.size(); ++i) {
      const auto& c = captures[i];
      for (const Status& s : {image::write_image(report + "/" + c.name + "_camera.png",
                                                 calibration::draw_residuals(c.white, *board, c.corners,
                                                                             cal->camera.views[i].residuals, {})),
                              image::write_image(report + "/" + c.name + "_decoded.png",
                                                 calibration::decoded_map_picture(c.map, c.corners))}) {
        if (!s) return fail(s, 1);
      }
    }
  }
  if (rig_in) {
    rig::RigFile out = *rig_in;
    rig::ProjectorBlock p;
    p.model = rig::ProjectorModel::pinhole;
    p.camera = cal->stereo.pair.right;
    p.from_ir_left = cal->stereo.pair.right_from_left * out.rgb->from_ir_left;
    p.rms = cal->stereo.rms;
    out.projector = p;
    if (Status s = rig::write_rig_file(output, out); !s) return fail(s, 1);
  }

  const auto& cam = cal->stereo.pair.left;
  const auto& proj = cal->stereo.pair.right;
  const auto& rel = cal->stereo.pair.right_from_left;
  if (args->has("json")) {
    std::printf("{\"captures\": [");
    for (std::size_t i = 0; i < captures.size(); ++i) {
      const auto& c = captures[i];
      std::printf(
          "%s{\"name\": \"%s\", \"decoded_fraction_in_board\": %.4f, \"local_fit_rms_px\": %.4f, "
          "\"camera_rms_px\": %.4f, \"projector_rms_px\": %.4f}",
          i ? ", " : "", c.name.c_str(), c.decoded_fraction, c.projector.fit_rms_px, cal->camera.views[i].rms,
          cal->projector.views[i].rms);
    }
    std::printf("], \"camera\": {\"rms_px\": %.4f, ", cal->camera.rms);
    print_matrix("model", cam, false);
    std::printf("}}, \"projector\": {\"rms_px\": %.4f, ", cal->projector.rms);
    print_matrix("model", proj, false);
    std::printf("}}, \"stereo\": {\"rms_px\": %.4f, \"R\": [", cal->stereo.rms);
    for (int k = 0; k < 9; ++k) std::printf("%s%.9f", k ? ", " : "", rel.R(k / 3, k % 3));
    std::printf("], \"T\": [%.6f, %.6f, %.6f]}}\n", rel.t.x(), rel.t.y(), rel.t.z());
    return 0;
  }
  std::printf("%-12s %8s %10s %12s %12s\n", "capture", "decoded", "local fit", "camera rms", "projector rms");
  for (std::size_t i = 0; i < captures.size(); ++i) {
    const auto& c = captures[i];
    std::printf("%-12s %7.1f%% %8.3f px %9.3f px %9.3f px\n", c.name.c_str(), 100 * c.decoded_fraction,
                c.projector.fit_rms_px, cal->camera.views[i].rms, cal->projector.views[i].rms);
  }
  std::printf("camera     %dx%d  fx %.2f fy %.2f cx %.2f cy %.2f  k1 %.4f  rms %.4f px\n", cam.width, cam.height,
              cam.fx, cam.fy, cam.cx, cam.cy, cam.distortion.k1, cal->camera.rms);
  std::printf("projector  %dx%d  fx %.2f fy %.2f cx %.2f cy %.2f  k1 %.4f  rms %.4f px\n", proj.width, proj.height,
              proj.fx, proj.fy, proj.cx, proj.cy, proj.distortion.k1, cal->projector.rms);
  std::printf("stereo     rms %.4f px  baseline %.3f (square units)\n", cal->stereo.rms, rel.t.norm());
  if (rig_in) std::printf("wrote %s (projector: pinhole, posed relative to IR-left)\n", output.c_str());
  return 0;
}

}  // namespace fabmark::cli
