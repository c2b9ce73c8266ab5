// SPDX-License-Identifier: MIT
// `fabmark layout spread --object cone|bunny|MESH --markers N --size MM -o LAYOUT.yaml`
// and `fabmark layout info LAYOUT.yaml`.
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/markers/layout_io.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark layout spread --object cone|bunny|MESH [--markers N] [--size MM] [--seed S]\n"
               "                             [--bunny PLY] -o LAYOUT.yaml\n"
               "       fabmark layout info LAYOUT.yaml\n");
  return 2;
}

int spread(const Args& args) {
  if (const Status s = args.reject_unknown({"object", "markers", "size", "seed", "bunny", "o"}); !s) {
    std::fprintf(stderr, "fabmark layout: %s\n", s.c_str());
    return 2;
  }
  const std::string object = args.get("object", "");
  const std::string out = args.get("o", "");
  if (object.empty() || out.empty()) return usage();
  if (const Status s = check_output_file(out); !s) {  // before the spreading, not after
    std::fprintf(stderr, "fabmark layout: %s\n", s.c_str());
    return 2;
  }
  const auto markers = args.integer("markers", 17, 3, 1000);
  const auto size = args.number("size", 10, 1, 200);
  const auto seed = args.integer("seed", 1, 0, 1LL << 40);
  for (const Status* s : {&markers.status(), &size.status(), &seed.status()}) {
    if (!s->is_ok()) {
      std::fprintf(stderr, "fabmark layout: %s\n", s->c_str());
      return 2;
    }
  }
  auto mesh = markers::load_object(object, bunny_ply(args));
  if (!mesh) {
    std::fprintf(stderr, "fabmark layout: %s\n", mesh.status().c_str());
    return 1;
  }
  markers::SpreadConfig config;
  config.markers = static_cast<int>(*markers);
  config.size_mm = *size;
  config.seed = static_cast<std::uint64_t>(*seed);
  std::fprintf(stderr, "placing %d markers of %.1f mm on %s ...\n", config.markers, config.size_mm, object.c_str());
  auto layout = markers::spread_markers(*mesh, object, config);
  if (!layout) {
    std::fprintf(stderr, "fabmark layout: %s\n", layout.status().c_str());
    return 1;
  }
  if (const Status s = markers::write_layout(out, *layout); !s) {
    std::fprintf(stderr, "fabmark layout: %s\n", s.c_str());
    return 1;
  }
  double closest = 1e30;
  for (Eigen::Index i = 0; i < layout->distances.rows(); ++i)
    for (Eigen::Index j = i + 1; j < layout->distances.cols(); ++j)
      closest = std::min(closest, layout->distances(i, j));
  std::printf("wrote %s: %zu markers on %s, closest pair %.1f mm apart\n", out.c_str(), layout->markers.size(),
              object.c_str(), closest);
  return 0;
}

int info(const std::string& path) {
  auto layout = markers::read_layout(path);
  if (!layout) {
    std::fprintf(stderr, "fabmark layout: %s\n", layout.status().c_str());
    return 1;
  }
  std::printf("layout %s: mesh %s, %zu markers\n", path.c_str(), layout->mesh.c_str(), layout->markers.size());
  for (std::size_t i = 0; i < layout->markers.size(); ++i) {
    const auto& m = layout->markers[i];
    std::printf("  %3zu  centre (%8.2f %8.2f %8.2f)  normal (%6.3f %6.3f %6.3f)  size %.1f\n", i, m.centre.x(),
                m.centre.y(), m.centre.z(), m.normal.x(), m.normal.y(), m.normal.z(), m.size);
  }
  return 0;
}

}  // namespace

int cmd_layout(int argc, char** argv) {
  // Args knows only --flags; the conventional -o is spelled --o inside.
  std::vector<std::string> words(argv, argv + argc);
  std::vector<char*> ptrs;
  for (auto& w : words) {
    if (w == "-o") w = "--o";
    ptrs.push_back(w.data());
  }
  auto args = Args::parse(argc, ptrs.data(), 0, {});
  if (!args) std::fprintf(stderr, "fabmark layout: %s\n", args.status().c_str());
  if (!args || args->positional().empty()) return usage();
  const auto& pos = args->positional();
  if (pos[0] == "spread" && pos.size() == 1) return spread(*args);
  if (pos[0] == "info" && pos.size() == 2) return info(pos[1]);
  return usage();
}

}  // namespace fabmark::cli
