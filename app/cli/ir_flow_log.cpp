// SPDX-License-Identifier: MIT
#include "app/cli/ir_flow_log.hpp"

namespace fabmark::cli {

namespace {

double seconds(MonoNs ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

bool IrFlowLog::update(const IrFlowSample& now) {
  const bool flows = now.pairs > last_.pairs;
  const auto restarts = static_cast<unsigned long long>(now.recoveries);
  if (now.fault_version > seen_fault_) {
    seen_fault_ = now.fault_version;
    // The first loss of an outage is told; the failed reopens after it are not
    // (each publishes a fault of its own).
    if (loss_ns_ == 0) {
      loss_ns_ = now.fault.at_ns;
      std::fprintf(out_, "fabmarkd: %s lost: %s\n", now.fault.camera, now.fault.message);
    }
  }
  if (loss_ns_ != 0) {
    // Back: a pair captured after the newest loss.
    if (now.back_ns > now.fault.at_ns) {
      std::fprintf(out_, "fabmarkd: IR pairs again %.2f s after the loss; %llu camera restarts so far\n",
                   seconds(now.back_ns - loss_ns_), restarts);
      loss_ns_ = 0;
    }
  } else if (!timing_out_ && !flows) {
    // No camera reported lost: every wait timed out (no trigger, no strobe, a
    // stalled driver).
    timing_out_ = true;
    std::fprintf(out_, "fabmarkd: no IR pairs for %.1f s; no camera reported lost, the frames time out\n",
                 seconds(now.now_ns - last_flow_ns_));
  }
  if (timing_out_ && flows) {
    timing_out_ = false;
    std::fprintf(out_, "fabmarkd: IR pairs again after %.1f s\n", seconds(now.now_ns - last_flow_ns_));
  }
  std::fflush(out_);
  if (flows) last_flow_ns_ = now.now_ns;
  last_ = now;
  return flows;
}

IrFlowSample sample_ir_flow(const pipeline::Appliance& appliance, MonoNs now_ns) {
  IrFlowSample s;
  s.now_ns = now_ns;
  s.pairs = appliance.pairs_captured();
  s.recoveries = appliance.camera_recoveries();
  // The fault first: a pair counted as back must come after it (appliance.cpp
  // clears the back time before it publishes a loss).
  if (!appliance.latest_camera_fault(s.fault, &s.fault_version)) s.fault_version = 0;
  s.back_ns = appliance.back_after_loss_ns();
  return s;
}

}  // namespace fabmark::cli
