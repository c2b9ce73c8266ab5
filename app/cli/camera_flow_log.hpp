// SPDX-License-Identifier: MIT
// fabmarkd's journal lines about the camera streams: when IR pairs stop arriving
// (and the camera fault the capture thread last reported), when they come back and
// after how long, and the same for the RGB camera the closed loop learns from. Fed
// once per status ping with the appliance's counters, off the real-time threads;
// the loop itself only counts (appliance.hpp).
#pragma once

#include <cstdint>
#include <cstdio>

#include "app/pipeline/appliance.hpp"
#include "platform/clock.hpp"

namespace fabmark::cli {

// One mailbox of camera losses and the time its stream came back.
struct CameraLossSample {
  std::uint64_t version = 0;    // 0: no loss published yet
  pipeline::CameraFault fault;  // the newest, when version > 0
  MonoNs back_ns = 0;           // the first frame after the newest loss (0: none yet)
};

struct CameraFlowSample {
  MonoNs now_ns = 0;
  std::uint64_t pairs = 0;       // Appliance::pairs_captured()
  std::uint64_t recoveries = 0;  // Appliance::camera_recoveries()
  CameraLossSample ir;           // Appliance::latest_camera_fault, back_after_loss_ns
  CameraLossSample rgb;          // Appliance::latest_rgb_fault, rgb_back_after_loss_ns
};

class CameraFlowLog {
 public:
  // `out` takes one line per event (stderr: the journal under systemd).
  CameraFlowLog(const CameraFlowSample& start, std::FILE* out) : out_(out), last_(start), last_flow_ns_(start.now_ns) {}

  // True while IR pairs arrived since the previous call.
  bool update(const CameraFlowSample& now);

 private:
  // An outage of one stream: told once when it begins, once when it ends.
  struct Outage {
    std::uint64_t seen = 0;  // the newest loss version looked at
    MonoNs loss_ns = 0;      // the outage's first loss (0: none open)
  };
  // Writes the lines `loss` calls for: its first loss, and the return once a frame
  // came after the newest ("<again> again 0.40 s after the loss<tail>"). True when
  // an outage was open at this sample.
  bool follow(Outage& outage, const CameraLossSample& loss, const char* again, const char* lost_tail,
              const char* again_tail);

  std::FILE* out_;
  CameraFlowSample last_;
  MonoNs last_flow_ns_;  // the last ping that saw new pairs
  Outage ir_;
  Outage rgb_;
  bool timing_out_ = false;  // IR pairs stopped without a lost camera
  bool wrote_ = false;       // a line since the last flush
};

// The appliance's counters now, for CameraFlowLog.
CameraFlowSample sample_camera_flow(const pipeline::Appliance& appliance, MonoNs now_ns);

}  // namespace fabmark::cli
