// SPDX-License-Identifier: MIT
// `fabmark eval WHAT`: the evaluations that print the project's headline numbers.
#include <cstdio>
#include <cstring>

#include "app/cli/commands.hpp"

namespace fabmark::cli {

int cmd_eval(int argc, char** argv) {
  if (argc >= 1 && std::strcmp(argv[0], "compensation") == 0) return cmd_eval_compensation(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "pose") == 0) return cmd_eval_pose(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "placement") == 0) return cmd_eval_placement(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "scenes") == 0) return cmd_eval_scenes(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "occlusion") == 0) return cmd_eval_occlusion(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "objects") == 0) return cmd_eval_objects(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "detection") == 0) return cmd_eval_detection(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "calibration") == 0) return cmd_eval_calibration(argc - 1, argv + 1);
  std::fprintf(stderr,
               "usage: fabmark eval compensation [--out DIR] [--json] [--distance MM] [--iterations N] [--rig FILE]\n"
               "                                [--seed N] [--moving-seconds S]   (the rig file as calibrate rig\n"
               "                                wrote it; default: the virtual rig, calibrated once and cached;\n"
               "                                S of the object moving at 0, 0.1 and 0.25 m/s, 0 to skip)\n"
               "       fabmark eval pose [--quick] [--json] [--objects cone,bunny] [--repeats N] [--plot OUT.png] ...\n"
               "       fabmark eval scenes [--scenes N] [--seed S] [--appearance A] [--quick] [--json]\n"
               "       fabmark eval occlusion [--poses N] [--positions N] [--radius-mm R] [--gap-mm G] [--quick]\n"
               "       fabmark eval objects [--counts 1,2,4] [--layouts A.yaml,B.yaml,...] [--seconds S] [--quick]\n"
               "       fabmark eval detection [--quick] [--json] [--appearance A] [--plot OUT.png] [--verbose]\n"
               "       fabmark eval calibration [--json] [--views N] [--projector-poses N] [--seconds S] [--out DIR]\n"
               "       fabmark eval placement [--object cone,bunny] [--layouts N] [--markers N] [--json] ...\n");
  return 2;
}

}  // namespace fabmark::cli
