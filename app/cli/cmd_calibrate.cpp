// SPDX-License-Identifier: MIT
// `fabmark calibrate`: rig calibration from chessboard photos. Detects the board
// in every image (progress on stderr), calibrates each camera (Zhang 2000), the
// IR-right and RGB cameras relative to IR-left, prints a per-image error table,
// optionally draws a report PNG per image, and writes the rig file atomically,
// only when every step succeeded.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "app/calibration/camera_calibration.hpp"
#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/residual_overlay.hpp"
#include "app/calibration/stereo_calibration.hpp"
#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/image/image_io.hpp"
#include "app/rig/rig_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

using calibration::BoardCorners;
using calibration::BoardSize;

int usage() {
  std::fprintf(stderr,
               "usage: fabmark calibrate --board WxH --square MM -o RIG.yaml [--json] [--report DIR]\n"
               "         --left IMG --right IMG ...      IR stereo pairs (repeat per pair, same order)\n"
               "       | --images IMG ... [--camera ir_left|ir_right|rgb]   one camera\n"
               "         [--rgb IMG --rgb-ir-left IMG ...] RGB images and the IR-left images taken with them\n"
               "         [--joint]                      refine intrinsics jointly with the stereo pose\n"
               "  WxH: inner corners per row x rows (9x6 for OpenCV's sample board); MM: square size,\n"
               "  the unit of every T in the rig file.\n");
  return 2;
}

// One input image and what became of it.
struct Shot {
  std::string camera;  // ir_left, ir_right, rgb
  std::string path;
  cv::Mat image;
  std::optional<BoardCorners> corners;
  std::string problem;                     // why there is no board
  std::vector<Eigen::Vector2d> residuals;  // projected - detected, after calibration
  double rms = -1;
};

struct Camera {
  std::vector<int> shots;  // indices into the shot list, input order
  calibration::CameraCalibration result;
};

std::string base_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// Loads and detects; never fails for a missing board (that is in the table),
// only for unreadable files and inconsistent image sizes.
Status detect_all(std::vector<Shot>& shots, BoardSize board, const calibration::DetectorOptions& options) {
  std::map<std::string, cv::Size> sizes;
  for (std::size_t k = 0; k < shots.size(); ++k) {
    Shot& s = shots[k];
    auto img = image::read_image(s.path);
    if (!img) return img.status();
    s.image = *img;
    if (s.image.depth() != CV_8U) {
      return Status::error(ErrorCode::unsupported, "%s: expected an 8-bit image (grey or colour)", s.path.c_str());
    }
    const auto [it, fresh] = sizes.emplace(s.camera, s.image.size());
    if (!fresh && it->second != s.image.size()) {
      return Status::error(ErrorCode::invalid_argument, "%s: image is %dx%d but the other %s images are %dx%d",
                           s.path.c_str(), s.image.cols, s.image.rows, s.camera.c_str(), it->second.width,
                           it->second.height);
    }
    auto corners = calibration::find_chessboard(s.image, board, options, s.path);
    if (corners) {
      s.corners = *corners;
    } else {
      s.problem = std::string(corners.status().message());
    }
    std::fprintf(stderr, "calibrate: [%zu/%zu] %-8s %s: %s\n", k + 1, shots.size(), s.camera.c_str(),
                 base_name(s.path).c_str(), s.corners ? "board found" : "no board");
  }
  return Status::ok();
}

Result<calibration::CameraCalibration> calibrate_one(std::vector<Shot>& shots, const std::vector<int>& indices,
                                                     const std::string& name, BoardSize board, double square) {
  std::vector<BoardCorners> views;
  std::vector<int> used;
  for (int k : indices) {
    if (shots[k].corners) {
      views.push_back(*shots[k].corners);
      used.push_back(k);
    }
  }
  if (views.size() < 3) {
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the board was found in %zu of %zu images; need at least 3 usable views", name.c_str(),
                         views.size(), indices.size());
  }
  std::fprintf(stderr, "calibrate: %s: calibrating from %zu views\n", name.c_str(), views.size());
  const cv::Size size = shots[used[0]].image.size();
  auto c = calibration::calibrate_camera(views, board, square, size.width, size.height);
  if (!c) {
    Status s = c.status();
    return s.prefix("%s: ", name.c_str());
  }
  for (std::size_t v = 0; v < used.size(); ++v) {
    shots[used[v]].residuals = c->views[v].residuals;
    shots[used[v]].rms = c->views[v].rms;
  }
  return c;
}

// Pairs (first[k], second[k]) where both images show the board.
std::vector<calibration::StereoView> pairs(const std::vector<Shot>& shots, const std::vector<int>& first,
                                           const std::vector<int>& second) {
  std::vector<calibration::StereoView> out;
  for (std::size_t k = 0; k < first.size() && k < second.size(); ++k) {
    if (shots[first[k]].corners && shots[second[k]].corners) {
      out.push_back({*shots[first[k]].corners, *shots[second[k]].corners});
    }
  }
  return out;
}

void print_table(const std::vector<Shot>& shots) {
  std::fprintf(stderr, "\n%-8s  %-28s  %-6s  %8s  %8s\n", "camera", "image", "board", "rms px", "max px");
  for (const auto& s : shots) {
    if (!s.corners) {
      std::fprintf(stderr, "%-8s  %-28s  %-6s  %8s  %8s  %s\n", s.camera.c_str(), base_name(s.path).c_str(), "-", "-",
                   "-", s.problem.c_str());
      continue;
    }
    double worst = 0;
    for (const auto& e : s.residuals) worst = std::max(worst, e.norm());
    if (s.rms >= 0) {
      std::fprintf(stderr, "%-8s  %-28s  %-6s  %8.3f  %8.3f\n", s.camera.c_str(), base_name(s.path).c_str(), "found",
                   s.rms, worst);
    } else {
      std::fprintf(stderr, "%-8s  %-28s  %-6s  %8s  %8s\n", s.camera.c_str(), base_name(s.path).c_str(), "found", "-",
                   "-");
    }
  }
  std::fprintf(stderr, "\n");
}

Status write_report(const std::string& dir, const std::vector<Shot>& shots, BoardSize board) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return Status::error(ErrorCode::io_error, "--report %s: cannot create directory: %s", dir.c_str(),
                         ec.message().c_str());
  for (const auto& s : shots) {
    if (!s.corners) continue;
    const cv::Mat overlay = calibration::draw_residuals(s.image, board, *s.corners, s.residuals, {});
    const std::string stem = std::filesystem::path(s.path).stem().string();
    FABMARK_TRY(image::write_image(dir + "/" + s.camera + "_" + stem + ".png", overlay));
  }
  std::fprintf(stderr, "calibrate: report images in %s\n", dir.c_str());
  return Status::ok();
}

void print_numbers(const double* v, int n) {
  for (int k = 0; k < n; ++k) std::printf("%s%.10g", k ? ", " : "", v[k]);
}

void print_json(const rig::RigFile& rig, bool stereo) {
  std::printf("{\"cameras\": {");
  const std::pair<const char*, const std::optional<rig::CameraBlock>*> cams[] = {
      {"ir_left", &rig.ir_left}, {"ir_right", &rig.ir_right}, {"rgb", &rig.rgb}};
  bool first = true;
  for (const auto& [name, cam] : cams) {
    if (!*cam) continue;
    const auto& c = (*cam)->camera;
    const double K[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
    const double D[5] = {c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2, c.distortion.k3};
    std::printf("%s\"%s\": {\"rms\": %.10g, \"K\": [", first ? "" : ", ", name, (*cam)->rms);
    print_numbers(K, 9);
    std::printf("], \"D\": [");
    print_numbers(D, 5);
    std::printf("], \"views_used\": %d, \"image_size\": [%d, %d]}", (*cam)->views, c.width, c.height);
    first = false;
  }
  std::printf("}");
  const auto pose = [](const char* key, double rms, const geometry::RigidTransform& p) {
    const double R[9] = {p.R(0, 0), p.R(0, 1), p.R(0, 2), p.R(1, 0), p.R(1, 1),
                         p.R(1, 2), p.R(2, 0), p.R(2, 1), p.R(2, 2)};
    std::printf(", \"%s\": {\"rms\": %.10g, \"R\": [", key, rms);
    print_numbers(R, 9);
    std::printf("], \"T\": [");
    print_numbers(p.t.data(), 3);
    std::printf("]}");
  };
  if (stereo) pose("stereo", rig.stereo_rms, rig.ir_right->from_ir_left);
  if (rig.rgb && rig.rgb->pose_calibrated) pose("rgb_from_ir_left", rig.rgb_rms, rig.rgb->from_ir_left);
  std::printf("}\n");
}

int fail(const Status& s) {
  std::fprintf(stderr, "fabmark calibrate: %s\nfabmark calibrate: no rig file written\n", s.c_str());
  return 1;
}

}  // namespace

Result<calibration::BoardSize> parse_board(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 2 || h < 2 ||
      w > 100 || h > 100) {
    return Status::error(ErrorCode::invalid_argument,
                         "--board %s: expected inner corners as WxH, e.g. 9x6 (2 to 100 each)", text.c_str());
  }
  return calibration::BoardSize{w, h};
}

int cmd_calibrate(int argc, char** argv) {
  if (argc > 0 && std::strcmp(argv[0], "projector") == 0) return cmd_calibrate_projector(argc - 1, argv + 1);
  auto args = Args::parse(argc, argv, 0, {"json", "joint", "help"}, {"left", "right", "images", "rgb", "rgb-ir-left"});
  if (!args) return std::fprintf(stderr, "fabmark calibrate: %s\n", args.status().c_str()), usage();
  if (args->has("help")) return usage(), 0;
  const Status known = args->reject_unknown({"board", "square", "left", "right", "images", "camera", "rgb",
                                             "rgb-ir-left", "output", "json", "report", "joint", "help"});
  if (!known) return std::fprintf(stderr, "fabmark calibrate: %s\n", known.c_str()), usage();
  // `-o FILE` arrives as two positionals (Args knows only --flags).
  std::string output = args->get("output", "");
  const auto& pos = args->positional();
  if (pos.size() == 2 && pos[0] == "-o" && output.empty()) {
    output = pos[1];
  } else if (!pos.empty()) {
    return std::fprintf(stderr, "fabmark calibrate: unexpected argument '%s'\n", pos[0].c_str()), usage();
  }
  if (output.empty()) return std::fprintf(stderr, "fabmark calibrate: -o RIG.yaml is required\n"), usage();
  // Before the images are read and the boards found, not after.
  if (Status s = check_output_file(output); !s) return fail(s);
  if (!args->has("board") || !args->has("square")) {
    return std::fprintf(stderr, "fabmark calibrate: --board and --square are required\n"), usage();
  }
  auto board = parse_board(args->get("board", ""));
  if (!board) return fail(board.status());
  auto square = args->number("square", 1.0, 1e-9, 1e9);
  if (!square) return fail(square.status());

  const auto left = args->get_all("left"), right = args->get_all("right"), single = args->get_all("images");
  const auto rgb = args->get_all("rgb"), rgb_ir = args->get_all("rgb-ir-left");
  const std::string single_camera = args->get("camera", "ir_left");
  if (single_camera != "ir_left" && single_camera != "ir_right" && single_camera != "rgb") {
    return fail(Status::error(ErrorCode::invalid_argument, "--camera %s: expected ir_left, ir_right or rgb",
                              single_camera.c_str()));
  }
  const bool stereo = !left.empty() || !right.empty();
  if (stereo == !single.empty()) {
    return std::fprintf(stderr, "fabmark calibrate: give either --left/--right pairs or --images\n"), usage();
  }
  if (stereo && left.size() != right.size()) {
    return fail(Status::error(ErrorCode::invalid_argument, "%zu --left images but %zu --right images; give pairs",
                              left.size(), right.size()));
  }
  if (rgb.size() != rgb_ir.size()) {
    return fail(Status::error(ErrorCode::invalid_argument, "%zu --rgb images but %zu --rgb-ir-left images; give pairs",
                              rgb.size(), rgb_ir.size()));
  }
  const bool has_ir_left = stereo || single_camera == "ir_left";
  if (!rgb.empty() && (!has_ir_left || single_camera == "rgb")) {
    return fail(
        Status::error(ErrorCode::invalid_argument, "--rgb needs the IR-left camera calibrated in the same run"));
  }

  std::vector<Shot> shots;
  std::map<std::string, std::vector<int>> by_camera;  // calibration images per camera
  std::vector<int> rgb_pair_ir, rgb_pair_rgb;
  const auto add = [&](const std::string& camera, const std::string& path) {
    shots.push_back({camera, path, {}, {}, {}, {}, -1});
    return static_cast<int>(shots.size()) - 1;
  };
  for (const auto& p : stereo ? left : single)
    by_camera[stereo ? "ir_left" : single_camera].push_back(add(stereo ? "ir_left" : single_camera, p));
  for (const auto& p : right) by_camera["ir_right"].push_back(add("ir_right", p));
  for (const auto& p : rgb) {
    const int k = add("rgb", p);
    by_camera["rgb"].push_back(k);
    rgb_pair_rgb.push_back(k);
  }
  for (const auto& p : rgb_ir) rgb_pair_ir.push_back(add("ir_left", p));

  if (Status s = detect_all(shots, *board, {}); !s) return fail(s);

  rig::RigFile rig;
  rig.square_size = *square;
  std::map<std::string, calibration::CameraCalibration> calibrated;
  for (const auto& [name, indices] : by_camera) {
    auto c = calibrate_one(shots, indices, name, *board, *square);
    if (!c) {
      print_table(shots);
      return fail(c.status());
    }
    calibrated[name] = *c;
    rig::CameraBlock rc;
    rc.camera = c->camera;
    rc.rms = c->rms;
    rc.views = static_cast<int>(c->views.size());
    rc.pose_calibrated = name == "ir_left";
    (name == "ir_left" ? rig.ir_left : name == "ir_right" ? rig.ir_right : rig.rgb) = rc;
  }
  const auto joint = args->has("joint") ? calibration::StereoIntrinsics::refined : calibration::StereoIntrinsics::fixed;
  // The RGB pose always keeps intrinsics fixed: refining IR-left again would
  // make it disagree with the IR stereo pose computed with it.
  const auto relate = [&](const std::vector<calibration::StereoView>& views, rig::CameraBlock& second, double& rms,
                          const char* what, calibration::StereoIntrinsics mode) -> Status {
    std::fprintf(stderr, "calibrate: %s: stereo from %zu pairs\n", what, views.size());
    auto s = calibration::calibrate_stereo(rig.ir_left->camera, second.camera, views, *board, *square, mode);
    if (!s) {
      Status st = s.status();
      return st.prefix("%s: ", what);
    }
    if (mode == calibration::StereoIntrinsics::refined) {
      rig.ir_left->camera = s->pair.left;
      second.camera = s->pair.right;
    }
    second.from_ir_left = s->pair.right_from_left;
    second.pose_calibrated = true;
    rms = s->rms;
    return Status::ok();
  };
  if (stereo) {
    if (Status s = relate(pairs(shots, by_camera["ir_left"], by_camera["ir_right"]), *rig.ir_right, rig.stereo_rms,
                          "ir_left/ir_right", joint);
        !s) {
      print_table(shots);
      return fail(s);
    }
  }
  if (!rgb.empty()) {
    if (Status s = relate(pairs(shots, rgb_pair_ir, rgb_pair_rgb), *rig.rgb, rig.rgb_rms, "ir_left/rgb",
                          calibration::StereoIntrinsics::fixed);
        !s) {
      print_table(shots);
      return fail(s);
    }
  }
  print_table(shots);
  if (args->has("report")) {
    if (Status s = write_report(args->get("report", ""), shots, *board); !s) return fail(s);
  }
  if (Status s = rig::write_rig_file(output, rig); !s) return fail(s);
  std::fprintf(stderr, "calibrate: wrote %s\n", output.c_str());
  if (args->has("json")) {
    print_json(rig, stereo);
  } else {
    for (const auto& [name, c] : calibrated) {
      std::printf("%-8s rms %.4f px  fx %.3f fy %.3f cx %.3f cy %.3f  (%zu views)\n", name.c_str(), c.rms, c.camera.fx,
                  c.camera.fy, c.camera.cx, c.camera.cy, c.views.size());
    }
    if (stereo)
      std::printf("stereo   rms %.4f px  baseline %.4f\n", rig.stereo_rms, rig.ir_right->from_ir_left.t.norm());
  }
  return 0;
}

}  // namespace fabmark::cli
