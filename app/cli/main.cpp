// SPDX-License-Identifier: MIT
// `fabmark`: the command-line front end of the appliance and its offline tools.
#include <cstdio>
#include <cstring>

#include "app/cli/commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int argc, char** argv);
  const char* summary;
};

// One line per subcommand; each lives in its own cmd_*.cpp.
constexpr Command kCommands[] = {
    {"run", fabmark::cli::cmd_run, "run the appliance on the virtual rig, with a live status line and a report"},
    {"mesh", fabmark::cli::cmd_mesh, "inspect or convert a mesh (PLY, OBJ, STL, primitives)"},
    {"sim", fabmark::cli::cmd_sim, "render what the virtual rig sees (IR pair, depth, ground truth)"},
    {"layout", fabmark::cli::cmd_layout, "place markers evenly on an object; inspect a layout file"},
    {"pose", fabmark::cli::cmd_pose, "6-DOF pose of the object in one IR stereo pair"},
    {"calibrate", fabmark::cli::cmd_calibrate,
     "calibrate the cameras from photos; calibrate rig: the whole rig on its devices"},
    {"bench", fabmark::cli::cmd_bench, "bench hil RIG.yaml: timing of the real cameras, strobe and projector"},
    {"place", fabmark::cli::cmd_place, "place markers with the genetic algorithm (paper section 3.2.2)"},
    {"export", fabmark::cli::cmd_export, "printable files with the markers in them, and a print report"},
    {"eval", fabmark::cli::cmd_eval, "evaluations on the virtual rig (pose, compensation, placement)"},
};

int usage(std::FILE* out) {
  std::fprintf(out, "usage: fabmark COMMAND [ARGS]\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
  return out == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(stderr);
  if (std::strcmp(argv[1], "help") == 0 || std::strcmp(argv[1], "--help") == 0) return usage(stdout);
  // `calibrate rig` drives devices: it lives with the rig assembly, not with the
  // file-based calibrate (which the calibration tests link alone).
  if (argc >= 3 && std::strcmp(argv[1], "calibrate") == 0 && std::strcmp(argv[2], "rig") == 0)
    return fabmark::cli::cmd_calibrate_rig(argc - 3, argv + 3);
  for (const auto& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 2, argv + 2);
  }
  std::fprintf(stderr, "fabmark: unknown command '%s'\n", argv[1]);
  return usage(stderr);
}
