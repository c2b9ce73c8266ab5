// SPDX-License-Identifier: MIT
#include "app/cli/run_report.hpp"

#include "app/cli/json_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace fabmark::cli {
namespace {

std::string number_or_null(double v, bool valid) {
  if (!valid || !std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

}  // namespace

std::string summary_json(const RunSummary& s) {
  char b[2048];
  std::snprintf(b, sizeof b,
                "{\"frames\": %llu, \"seconds\": %.3f, \"rate_hz\": %.3f, \"fps\": %.3f, \"pairs_per_s\": %.3f, "
                "\"appliance_frame_ms\": {\"p50\": %.4f, \"p99\": %.4f}, "
                "\"latency_ms\": {\"p50\": %.4f, \"p99\": %.4f}, \"period_jitter_ms\": {\"p99\": %.4f}, "
                "\"pose_error_mm\": {\"mean\": %s}, \"tracked_fraction\": %.4f, "
                "\"compensation_error\": {\"mean\": %s}, \"deadline_misses\": %llu, \"frames_missed\": %llu, "
                "\"steady_state_allocations\": %s}",
                static_cast<unsigned long long>(s.frames), s.seconds, s.rate_hz, s.fps, s.pairs_per_s, s.frame_ms_p50,
                s.frame_ms_p99, s.latency_ms_p50, s.latency_ms_p99, s.jitter_ms_p99,
                number_or_null(s.pose_error_mm_mean, s.pose_error_mm_mean >= 0).c_str(), s.tracked_fraction,
                number_or_null(s.compensation_error_mean, s.compensation_error_mean >= 0).c_str(),
                static_cast<unsigned long long>(s.deadline_misses), static_cast<unsigned long long>(s.frames_missed),
                s.steady_state_allocations < 0 ? "null" : std::to_string(s.steady_state_allocations).c_str());
  std::string json = b;
  json.pop_back();  // the closing brace: the misregistration and the world follow
  json +=
      ", \"misregistration_mm\": {\"exposure\": " +
      number_or_null(s.misregistration_exposure_mm, s.misregistration_exposure_mm >= 0) +
      ", \"photon\": " + number_or_null(s.misregistration_photon_mm, s.misregistration_photon_mm >= 0) +
      ", \"photon_predicted\": " + number_or_null(s.misregistration_predicted_mm, s.misregistration_predicted_mm >= 0) +
      "}, \"prediction\": " + (s.predicted ? "true" : "false");
  if (!s.texture.empty()) {
    // The texture may be an image's path: escaped, and outside the fixed buffer.
    json += ", \"texture\": \"" + json_escape(s.texture) + "\"";
    char rgb[320];
    std::snprintf(rgb, sizeof rgb,
                  ", \"camera_rate_hz\": %.3f, \"rgb\": {\"latency_ms\": {\"p50\": %.4f, "
                  "\"p99\": %.4f}, \"paired\": %llu, \"unpaired\": %llu}",
                  s.camera_rate_hz, s.rgb_latency_ms_p50, s.rgb_latency_ms_p99,
                  static_cast<unsigned long long>(s.rgb_paired), static_cast<unsigned long long>(s.rgb_unpaired));
    json += rgb;
    if (s.uncompensated_error >= 0)
      json += ", \"before_after\": {\"uncompensated\": " + number_or_null(s.uncompensated_error, true) +
              ", \"compensated\": " + number_or_null(s.compensated_error, s.compensated_error >= 0) + "}";
  }
  if (!s.further.empty()) {
    json += ", \"further_objects\": [";
    for (std::size_t k = 0; k < s.further.size(); ++k) {
      const RunSummary::FurtherObject& o = s.further[k];
      json += (k ? ", " : "") + std::string("{\"object\": ") + json_quote(o.name) +
              ", \"tracked_fraction\": " + number_or_null(o.tracked_fraction, true) +
              ", \"pose_error_mm\": {\"mean\": " + number_or_null(o.pose_error_mm_mean, o.pose_error_mm_mean >= 0) +
              "}, \"wrong_poses\": " + std::to_string(o.wrong) + "}";
    }
    json += "]";
  }
  if (!s.world_json.empty()) json += ", \"world\": " + s.world_json;
  return json + "}";
}

std::string summary_text(const RunSummary& s) {
  char b[2048];
  std::snprintf(
      b, sizeof b,
      "fabmark run: the appliance on the virtual rig\n"
      "  frames presented      %llu in %.1f s (%.1f fps; configured %.0f Hz)\n"
      "  IR pairs processed    %.1f per s (the virtual rig renders them on this machine's CPU)\n"
      "  appliance work/frame  p50 %.2f ms, p99 %.2f ms (track + project + present; simulator excluded)\n"
      "  capture -> vblank     p50 %.1f ms, p99 %.1f ms\n"
      "  vblank jitter         p99 %.3f ms\n"
      "  tracked               %.1f %% of frames\n"
      "  pose error            %s mm (mean marker position error against ground truth)\n"
      "  compensation error    %s (mean |capture - target| over the object, 0-255)\n"
      "  RGB camera            %.1f frames/s taken, exposure -> taken p50 %.1f ms, p99 %.1f ms\n"
      "  misregistration       %s mm at exposure, %s mm when shown, %s mm shown with prediction%s\n"
      "  deadline misses       %llu;  camera frames missed %llu (sequence gaps and timeouts: here mostly\n"
      "                        exposures that came while the virtual rig was still rendering the last pair)\n"
      "  steady-state allocs   %s\n"
      "  real-time             %s\n",
      static_cast<unsigned long long>(s.frames), s.seconds, s.fps, s.rate_hz, s.pairs_per_s, s.frame_ms_p50,
      s.frame_ms_p99, s.latency_ms_p50, s.latency_ms_p99, s.jitter_ms_p99, 100 * s.tracked_fraction,
      number_or_null(s.pose_error_mm_mean, s.pose_error_mm_mean >= 0).c_str(),
      s.compensation_error_mean >= 0 ? number_or_null(s.compensation_error_mean, true).c_str() : "not in the loop",
      s.camera_rate_hz, s.rgb_latency_ms_p50, s.rgb_latency_ms_p99,
      number_or_null(s.misregistration_exposure_mm, s.misregistration_exposure_mm >= 0).c_str(),
      number_or_null(s.misregistration_photon_mm, s.misregistration_photon_mm >= 0).c_str(),
      number_or_null(s.misregistration_predicted_mm, s.misregistration_predicted_mm >= 0).c_str(),
      s.predicted ? " (projected)" : " (not projected: --no-predict)",
      static_cast<unsigned long long>(s.deadline_misses), static_cast<unsigned long long>(s.frames_missed),
      s.steady_state_allocations < 0
          ? "not measured"
          : (std::to_string(s.steady_state_allocations) + " over " + std::to_string(s.steady_state_frames) + " frames")
                .c_str(),
      s.realtime_note.empty() ? "SCHED_FIFO, memory locked" : s.realtime_note.c_str());
  std::string text = b;
  if (s.uncompensated_error >= 0) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "  markers diminished    error %.1f with the texture projected as it is, %.1f compensated "
                  "(compensation.png)\n",
                  s.uncompensated_error, s.compensated_error);
    text += line;
  }
  for (const RunSummary::FurtherObject& o : s.further) {
    char line[400];
    std::snprintf(line, sizeof line, "  also tracked          %s: %.1f %% of IR pairs, pose error %s mm, %llu wrong\n",
                  o.name.c_str(), 100 * o.tracked_fraction,
                  number_or_null(o.pose_error_mm_mean, o.pose_error_mm_mean >= 0).c_str(),
                  static_cast<unsigned long long>(o.wrong));
    text += line;
  }
  return text;
}

cv::Mat plot_series(const std::vector<float>& values, const std::string& title, const std::string& unit, double fps) {
  const int w = 900, h = 320, left = 70, right = 20, top = 40, bottom = 45;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  float vmax = 0;
  for (float v : values) vmax = std::max(vmax, v);
  if (vmax <= 0) vmax = 1;
  vmax *= 1.1f;
  const cv::Scalar axis(60, 60, 60), line(180, 90, 20), grid(225, 225, 225);
  for (int k = 0; k <= 4; ++k) {
    const int y = top + (h - top - bottom) * k / 4;
    cv::line(img, {left, y}, {w - right, y}, grid, 1);
    char lab[32];
    std::snprintf(lab, sizeof lab, "%.2f", vmax * static_cast<float>(4 - k) / 4);
    cv::putText(img, lab, {5, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, axis, 1);
  const auto n = static_cast<int>(values.size());
  cv::Point prev(-1, -1);
  for (int i = 0; i < n; ++i) {
    if (values[static_cast<std::size_t>(i)] < 0) {
      prev = {-1, -1};
      continue;
    }
    const cv::Point p(left + (w - left - right) * i / std::max(1, n - 1),
                      h - bottom - static_cast<int>((h - top - bottom) * values[static_cast<std::size_t>(i)] / vmax));
    if (prev.x >= 0)
      cv::line(img, prev, p, line, 1, cv::LINE_AA);
    else
      cv::circle(img, p, 1, line, -1);
    prev = p;
  }
  cv::putText(img, title + " [" + unit + "]", {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, axis, 1, cv::LINE_AA);
  char xl[64];
  std::snprintf(xl, sizeof xl, "time [s], %d frames over %.1f s", n, fps > 0 ? n / fps : 0.0);
  cv::putText(img, xl, {left, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  return img;
}

}  // namespace fabmark::cli
