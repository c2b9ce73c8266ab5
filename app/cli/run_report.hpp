// SPDX-License-Identifier: MIT
// The report folder of `fabmark run`: pictures a newcomer understands in a minute
// (the IR pair with detections and the markers reprojected at the estimated pose,
// what the projector showed, pose error and frame time over the run) and the
// summary numbers as text and JSON.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::cli {

struct RunSummary {
  double seconds = 0;
  std::uint64_t frames = 0;
  double rate_hz = 0;
  double fps = 0;
  double pairs_per_s = 0;
  double frame_ms_p50 = 0, frame_ms_p99 = 0;
  double latency_ms_p50 = 0, latency_ms_p99 = 0;
  double jitter_ms_p99 = 0;
  double pose_error_mm_mean = -1;  // < 0: never tracked
  double tracked_fraction = 0;
  double compensation_error_mean = -1;  // < 0: no compensation in the loop
  std::string texture;                  // what the compensation shows ("" without)
  // The report's pictures (compensation_report.hpp): the error of the texture
  // projected as it is and of the last compensated frame (< 0: not made).
  double uncompensated_error = -1, compensated_error = -1;
  // The RGB camera as the loop saw it: frames per second taken, exposure start ->
  // taken by the loop, and (surface memory) frames paired with the projector frame
  // of their exposure or not.
  double camera_rate_hz = 0;
  double rgb_latency_ms_p50 = 0, rgb_latency_ms_p99 = 0;
  std::uint64_t rgb_paired = 0, rgb_unpaired = 0;
  // Mean misregistration of the projection on the object (< 0: not scored): with the
  // pose at its IR exposure; as shown (the vblank), without and with prediction.
  double misregistration_exposure_mm = -1, misregistration_photon_mm = -1, misregistration_predicted_mm = -1;
  bool predicted = false;  // the loop projected predicted poses
  std::string world_json;  // the virtual world's effects and motion, a JSON object ("" on hardware)
  std::uint64_t deadline_misses = 0;
  std::uint64_t frames_missed = 0;
  std::int64_t steady_state_allocations = -1;
  std::uint64_t steady_state_frames = 0;
  std::string realtime_note;
  // Further objects tracked beside the first (fabmark run --further-objects): each
  // one's name, the share of IR pairs it was tracked in, its mean pose error and
  // poses off by more than eval::kWrongPoseMm.
  struct FurtherObject {
    std::string name;
    double tracked_fraction = 0;
    double pose_error_mm_mean = -1;
    std::uint64_t wrong = 0;
  };
  std::vector<FurtherObject> further;
};

std::string summary_json(const RunSummary& s);
std::string summary_text(const RunSummary& s);

// A line chart of `values` (one per frame; negative = no value) as a PNG picture.
cv::Mat plot_series(const std::vector<float>& values, const std::string& title, const std::string& unit, double fps);

}  // namespace fabmark::cli
