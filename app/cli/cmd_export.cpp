// SPDX-License-Identifier: MIT
// `fabmark export --object MESH|cone|bunny --layout L.yaml --appearance A --printer P -o DIR [--json]`:
// printable files with the layout's markers in them, and the print report.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/rig_option.hpp"
#include "app/fabrication/exporter.hpp"
#include "app/markers/layout_io.hpp"
#include "app/markers/paper_objects.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark export --object MESH|cone|bunny --layout L.yaml --appearance naive|smoothing|covering\n"
               "                      --printer fullcolour|dual-fdm -o DIR [--json] [--force]\n"
               "                      [--dpi 600] [--marker-rgb 77,77,77] [--background-rgb 255,255,255]\n"
               "                      [--sigma 0.04|auto] [--rig R] [--gutter 8]\n"
               "                      [--cover 0.4] [--inlay-depth 1.0] [--nozzle 0.4] [--bunny PLY]\n"
               "  --sigma: smoothing blur in units of the marker size; auto: per size, the largest the IR camera\n"
               "           of --rig R (default: the virtual rig's) still detects (paper section 3.2.1)\n");
  return 2;
}

Result<fabrication::Rgb> parse_rgb(const std::string& flag, const std::string& text) {
  fabrication::Rgb rgb{};
  int r = -1, g = -1, b = -1;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d%c", &r, &g, &b, &tail) != 3 || r < 0 || r > 255 || g < 0 || g > 255 ||
      b < 0 || b > 255) {
    return Status::error(ErrorCode::invalid_argument, "--%s '%s': expected R,G,B with each 0 to 255", flag.c_str(),
                         text.c_str());
  }
  rgb = {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b)};
  return rgb;
}

Status read_options(const Args& args, fabrication::ExportOptions& o) {
  if (!markers::parse_appearance(args.get("appearance", ""), o.appearance)) {
    return Status::error(ErrorCode::invalid_argument, "--appearance: expected naive, smoothing or covering");
  }
  if (!fabrication::parse_printer(args.get("printer", ""), o.printer)) {
    return Status::error(ErrorCode::invalid_argument, "--printer: expected fullcolour or dual-fdm");
  }
  struct NumberFlag {
    const char* name;
    double* value;
    double min, max;
  };
  double gutter = o.gutter_texels;
  if (args.get("sigma", "") != "auto") {
    const auto sigma = args.number("sigma", o.smoothing_sigma_s, 0, 0.25);
    if (!sigma) return sigma.status();
    o.smoothing_sigma_s = *sigma;
  }
  const NumberFlag numbers[] = {{"dpi", &o.dpi, 50, 4800},
                                {"cover", &o.cover_mm, 0.05, 5},
                                {"inlay-depth", &o.inlay_depth_mm, 0.1, 20},
                                {"nozzle", &o.nozzle_mm, 0.05, 2},
                                {"gutter", &gutter, 1, 64}};
  for (const auto& f : numbers) {
    const auto v = args.number(f.name, *f.value, f.min, f.max);
    if (!v) return v.status();
    *f.value = *v;
  }
  o.gutter_texels = static_cast<int>(gutter);
  if (args.has("marker-rgb")) {
    auto rgb = parse_rgb("marker-rgb", args.get("marker-rgb", ""));
    if (!rgb) return rgb.status();
    o.marker_rgb = *rgb;
  }
  if (args.has("background-rgb")) {
    auto rgb = parse_rgb("background-rgb", args.get("background-rgb", ""));
    if (!rgb) return rgb.status();
    o.background_rgb = *rgb;
  }
  return Status::ok();
}

}  // namespace

int cmd_export(int argc, char** argv) {
  std::vector<std::string> words(argv, argv + argc);
  std::vector<char*> ptrs;
  for (auto& w : words) {
    if (w == "-o") w = "--o";  // Args knows only --flags
    ptrs.push_back(w.data());
  }
  auto args = Args::parse(argc, ptrs.data(), 0, {"json", "force"});
  if (!args) std::fprintf(stderr, "fabmark export: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (const Status s = args->reject_unknown({"object", "layout", "appearance", "printer", "o", "json", "dpi",
                                             "marker-rgb", "background-rgb", "sigma", "gutter", "cover", "inlay-depth",
                                             "nozzle", "bunny", "rig", "force"});
      !s) {
    std::fprintf(stderr, "fabmark export: %s\n", s.c_str());
    return 2;
  }
  fabrication::ExportRequest rq;
  rq.object = args->get("object", "");
  rq.layout_name = args->get("layout", "");
  rq.out_dir = args->get("o", "");
  if (rq.object.empty() || rq.layout_name.empty() || rq.out_dir.empty() || !args->has("appearance") ||
      !args->has("printer")) {
    return usage();
  }
  if (const Status s = read_options(*args, rq.options); !s) {
    std::fprintf(stderr, "fabmark export: %s\n", s.c_str());
    return 2;
  }
  // Before the baking, and never over an earlier export unasked.
  if (const Status s = prepare_report_folder(rq.out_dir, args->has("force")); !s) {
    std::fprintf(stderr, "fabmark export: -o: %s\n", s.c_str());
    return 1;
  }
  auto mesh = markers::load_object(rq.object, bunny_ply(*args));
  if (!mesh) {
    std::fprintf(stderr, "fabmark export: %s\n", mesh.status().c_str());
    return 1;
  }
  auto layout = markers::read_layout(rq.layout_name);
  if (!layout) {
    std::fprintf(stderr, "fabmark export: %s\n", layout.status().c_str());
    return 1;
  }
  if (layout->mesh != rq.object) {
    std::fprintf(stderr, "fabmark export: note: %s was made for '%s', exporting it on '%s'\n", rq.layout_name.c_str(),
                 layout->mesh.c_str(), rq.object.c_str());
  }
  if (args->get("sigma", "") == "auto") {
    if (rq.options.appearance != markers::Appearance::smoothing) {
      std::fprintf(stderr, "fabmark export: --sigma auto is for --appearance smoothing\n");
      return 2;
    }
    // Paper 3.2.1: the largest blur the rig's IR cameras still detect, per size.
    fabrication::SmoothingDesignConfig design;
    // The rig file's calibrated IR-left camera (the built-in rig's without --rig).
    auto rig = rig_file_option(*args);
    if (rig && !rig->ir_left)
      rig = Status::error(ErrorCode::not_found, "%s: no ir_left block: the design needs the IR camera's model",
                          args->get("rig", "").c_str());
    if (!rig) {
      std::fprintf(stderr, "fabmark export: %s\n", rig.status().c_str());
      return 1;
    }
    design.camera = rig->ir_left->camera;
    std::vector<double> sizes;
    for (const auto& m : layout->markers)
      if (std::find(sizes.begin(), sizes.end(), m.size) == sizes.end()) sizes.push_back(m.size);
    for (const double size : sizes) {
      std::fprintf(stderr, "designing the smoothing blur for %.1f mm markers ...\n", size);
      auto d = fabrication::design_smoothing(size, design);
      if (!d) {
        std::fprintf(stderr, "fabmark export: %s\n", d.status().c_str());
        return 1;
      }
      rq.smoothing.push_back(*d);
    }
  }
  rq.mesh = std::move(*mesh);
  rq.layout = std::move(*layout);
  const bool json = args->has("json");
  auto report =
      fabrication::export_print(rq, [](const std::string& line) { std::fprintf(stderr, "%s ...\n", line.c_str()); });
  if (!report) {
    std::fprintf(stderr, "fabmark export: %s\n", report.status().c_str());
    return 1;
  }
  std::fputs(json ? fabrication::report_json(*report).c_str() : fabrication::report_text(*report).c_str(), stdout);
  return 0;
}

}  // namespace fabmark::cli
