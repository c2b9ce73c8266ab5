// SPDX-License-Identifier: MIT
// fabmarkd's journal lines about the IR pair stream: when pairs stop arriving (and
// the camera fault the capture thread last reported), when they come back and
// after how long, and a camera lost and restarted between two status pings. Fed
// once per status ping with the appliance's counters, off the real-time threads;
// the loop itself only counts (appliance.hpp).
#pragma once

#include <cstdint>
#include <cstdio>

#include "app/pipeline/appliance.hpp"
#include "platform/clock.hpp"

namespace fabmark::cli {

struct IrFlowSample {
  MonoNs now_ns = 0;
  std::uint64_t pairs = 0;          // Appliance::pairs_captured()
  std::uint64_t recoveries = 0;     // Appliance::camera_recoveries()
  MonoNs back_ns = 0;               // Appliance::back_after_loss_ns()
  std::uint64_t fault_version = 0;  // 0: no fault published yet
  pipeline::CameraFault fault;      // the newest, when fault_version > 0
};

class IrFlowLog {
 public:
  // `out` takes one line per event (stderr: the journal under systemd).
  IrFlowLog(const IrFlowSample& start, std::FILE* out) : out_(out), last_(start), last_flow_ns_(start.now_ns) {}

  // True while pairs arrived since the previous call.
  bool update(const IrFlowSample& now);

 private:
  std::FILE* out_;
  IrFlowSample last_;
  MonoNs last_flow_ns_;           // the last ping that saw new pairs
  std::uint64_t seen_fault_ = 0;  // the newest fault version looked at
  MonoNs loss_ns_ = 0;            // an open outage's first loss (0: none open)
  bool timing_out_ = false;       // an open outage without a lost camera
};

// The appliance's counters now, for IrFlowLog.
IrFlowSample sample_ir_flow(const pipeline::Appliance& appliance, MonoNs now_ns);

}  // namespace fabmark::cli
