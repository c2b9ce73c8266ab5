// SPDX-License-Identifier: MIT
// `fabmark bench KIND ...`: the measurement commands, one cmd_bench_*.cpp each.
#include <cstdio>
#include <cstring>

#include "app/cli/commands.hpp"

namespace fabmark::cli {

int cmd_bench(int argc, char** argv) {
  if (argc >= 1 && std::strcmp(argv[0], "hil") == 0) return cmd_bench_hil(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "loop") == 0) return cmd_bench_loop(argc - 1, argv + 1);
  if (argc >= 1 && std::strcmp(argv[0], "soak") == 0) return cmd_bench_soak(argc - 1, argv + 1);
  std::fprintf(
      stderr,
      "usage: fabmark bench hil RIG.yaml [--frames N]   timing of the real cameras, strobe and projector\n"
      "       fabmark bench loop [--rate HZ] [--seconds N]  the appliance's loop on replayed virtual-rig frames\n"
      "       fabmark bench soak [--minutes N]  the tracking loop for hours: memory, allocations, misses per minute\n");
  return 2;
}

}  // namespace fabmark::cli
