// SPDX-License-Identifier: MIT
// The `fabmark` subcommands. Each takes the arguments after its own name and
// returns the process exit code (0 ok, 1 failed, 2 bad usage).
#pragma once

#include "platform/status.hpp"

namespace fabmark::cli {

class Args;
struct RigCalibrationRun;

int cmd_mesh(int argc, char** argv);
int cmd_sim(int argc, char** argv);
int cmd_layout(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_calibrate(int argc, char** argv);
int cmd_calibrate_projector(int argc, char** argv);
int cmd_calibrate_rig(int argc, char** argv);
// The options `calibrate rig` and `eval calibration` share: --board, --square,
// --views, --projector-poses, --projector-model.
Status parse_rig_calibration(const Args& args, RigCalibrationRun& run);
int cmd_eval_calibration(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_bench_loop(int argc, char** argv);
int cmd_bench_soak(int argc, char** argv);
int cmd_bench_hil(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_eval_compensation(int argc, char** argv);
int cmd_pose(int argc, char** argv);
int cmd_eval_pose(int argc, char** argv);
int cmd_eval_detection(int argc, char** argv);
int cmd_eval_scenes(int argc, char** argv);
int cmd_eval_occlusion(int argc, char** argv);
int cmd_eval_objects(int argc, char** argv);
int cmd_eval_placement(int argc, char** argv);
int cmd_place(int argc, char** argv);
int cmd_export(int argc, char** argv);

}  // namespace fabmark::cli
