// SPDX-License-Identifier: MIT
// What the projector output is asked for (drivers/README.md documents each key).
#pragma once

#include <string>

namespace fabmark::drivers::drm {

struct DrmConfig {
  std::string card = "/dev/dri/card0";
  std::string connector;  // "HDMI-A-1", "Virtual-1"; empty: the first connected one
  int width = 0;          // 0: the connector's preferred mode
  int height = 0;
  double refresh_hz = 0;     // 0: any refresh at that size (the first listed, usually the highest)
  int buffers = 2;           // 2 (double) or 3 (triple: acquire() never waits for a flip)
  bool allow_atomic = true;  // false forces legacy SETCRTC + PAGE_FLIP
  // Attach the card's writeback connector, for copies of what is scanned out
  // (DrmProjector::request_scanout_copy). Needs atomic KMS and a card that has one.
  bool writeback = false;
};

}  // namespace fabmark::drivers::drm
