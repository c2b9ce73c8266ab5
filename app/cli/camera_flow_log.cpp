// SPDX-License-Identifier: MIT
#include "app/cli/camera_flow_log.hpp"

namespace fabmark::cli {

namespace {

double seconds(MonoNs ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

bool CameraFlowLog::follow(Outage& outage, const CameraLossSample& loss, const char* again, const char* lost_tail,
                           const char* again_tail) {
  if (loss.version > outage.seen) {
    outage.seen = loss.version;
    // The first loss of an outage is told; the failed reopens after it are not
    // (each publishes a fault of its own).
    if (outage.loss_ns == 0) {
      outage.loss_ns = loss.fault.at_ns;
      std::fprintf(out_, "fabmarkd: %s lost: %s%s\n", loss.fault.camera, loss.fault.message, lost_tail);
      wrote_ = true;
    }
  }
  if (outage.loss_ns == 0) return false;
  // Back: a frame after the newest loss.
  if (loss.back_ns > loss.fault.at_ns) {
    std::fprintf(out_, "fabmarkd: %s again %.2f s after the loss%s\n", again, seconds(loss.back_ns - outage.loss_ns),
                 again_tail);
    wrote_ = true;
    outage.loss_ns = 0;
  }
  return true;
}

bool CameraFlowLog::update(const CameraFlowSample& now) {
  const bool flows = now.pairs > last_.pairs;
  char restarts[48];
  std::snprintf(restarts, sizeof restarts, "; %llu camera restarts so far",
                static_cast<unsigned long long>(now.recoveries));
  if (!follow(ir_, now.ir, "IR pairs", "", restarts) && !timing_out_ && !flows) {
    // No camera reported lost: every wait timed out (no trigger, no strobe, a
    // stalled driver).
    timing_out_ = true;
    std::fprintf(out_, "fabmarkd: no IR pairs for %.1f s; no camera reported lost, the frames time out\n",
                 seconds(now.now_ns - last_flow_ns_));
    wrote_ = true;
  }
  if (timing_out_ && flows) {
    timing_out_ = false;
    std::fprintf(out_, "fabmarkd: IR pairs again after %.1f s\n", seconds(now.now_ns - last_flow_ns_));
    wrote_ = true;
  }
  // The projection goes on without the RGB camera; only the closed loop stops.
  (void)follow(rgb_, now.rgb, "RGB frames", "; the compensation keeps what it learnt until the camera is back", "");
  if (wrote_) {
    std::fflush(out_);
    wrote_ = false;
  }
  if (flows) last_flow_ns_ = now.now_ns;
  last_ = now;
  return flows;
}

CameraFlowSample sample_camera_flow(const pipeline::Appliance& appliance, MonoNs now_ns) {
  CameraFlowSample s;
  s.now_ns = now_ns;
  s.pairs = appliance.pairs_captured();
  s.recoveries = appliance.camera_recoveries();
  // The fault first: a frame counted as back must come after it (appliance.cpp
  // clears the back time before it publishes a loss).
  if (!appliance.latest_camera_fault(s.ir.fault, &s.ir.version)) s.ir.version = 0;
  s.ir.back_ns = appliance.back_after_loss_ns();
  if (!appliance.latest_rgb_fault(s.rgb.fault, &s.rgb.version)) s.rgb.version = 0;
  s.rgb.back_ns = appliance.rgb_back_after_loss_ns();
  return s;
}

}  // namespace fabmark::cli
