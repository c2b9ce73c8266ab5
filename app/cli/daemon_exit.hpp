// SPDX-License-Identifier: MIT
// fabmarkd's exit codes, as systemd reads them. A restart cures a device that
// went away or was not there yet (a camera enumerated late, a projector unplugged
// and back); it cannot cure a wrong config or command line, so those have codes of
// their own that toolchain/fabmarkd.service lists in RestartPreventExitStatus=.
// The values are BSD sysexits.h's, which systemctl status names (CONFIG,
// UNAVAILABLE, USAGE) so the person reading it knows which it was.
#pragma once

namespace fabmark::cli {

enum DaemonExit : int {
  kExitStopped = 0,      // SIGTERM or SIGINT, at any moment (also during start-up)
  kExitUsage = 64,       // EX_USAGE: the command line is wrong (do not restart)
  kExitDeviceLost = 69,  // EX_UNAVAILABLE: a device could not be opened or was lost (restart)
  kExitBadConfig = 78,   // EX_CONFIG: the config, or a file it names, is wrong (do not restart)
};

}  // namespace fabmark::cli
