// SPDX-License-Identifier: MIT
#include "app/cli/compensation_report.hpp"

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "app/cli/run_report.hpp"
#include "app/eval/compensation_scene.hpp"
#include "app/image/image_io.hpp"
#include "app/pipeline/compensation_inputs.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::cli {
namespace {

// The object's pixels: where the target has a colour (every texture lies in
// [low, high] of full scale, never black, and no surface is black).
cv::Mat object_mask(const cv::Mat& target_rgb) {
  cv::Mat grey;
  cv::cvtColor(target_rgb, grey, cv::COLOR_RGB2GRAY);
  return grey > 0;
}

double mean_error(const cv::Mat& capture, const cv::Mat& target, const cv::Mat& mask) {
  double sum = 0;
  std::size_t n = 0;
  for (int y = 0; y < target.rows; ++y) {
    const auto* c = capture.ptr<std::uint8_t>(y);
    const auto* t = target.ptr<std::uint8_t>(y);
    const auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < target.cols; ++x) {
      if (m[x] == 0) continue;
      for (int k = 0; k < 3; ++k) sum += std::abs(c[3 * x + k] - t[3 * x + k]);
      ++n;
    }
  }
  return n > 0 ? sum / (3.0 * static_cast<double>(n)) : -1;
}

// A picture with a caption strip above it (BGR, for the PNG).
cv::Mat captioned(const cv::Mat& rgb, const std::string& caption, const std::string& detail) {
  constexpr int kStrip = 46;
  cv::Mat out(rgb.rows + kStrip, rgb.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bgr.copyTo(out(cv::Rect(0, kStrip, rgb.cols, rgb.rows)));
  const cv::Scalar ink(40, 40, 40);
  cv::putText(out, caption, {8, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  cv::putText(out, detail, {8, 38}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  return out;
}

}  // namespace

Result<CompensationPictures> write_compensation_report(const std::string& dir, eval::VirtualAppliance& v,
                                                       double camera_rate_hz) {
  pipeline::CompensationStage* stage = v.compensation();
  const pipeline::MeasuredProjection* measured = v.measured();
  if (stage == nullptr || measured == nullptr)
    return Status::error(ErrorCode::invalid_argument, "compensation report: the run had no compensation");
  const cv::Mat& target = stage->target();
  const cv::Mat& after = stage->capture();
  if (target.empty() || after.size() != target.size())
    return Status::error(ErrorCode::not_found,
                         "compensation report: the appliance saw no RGB frame of the object (too short a run?)");

  // The texture projected as it is: the target through the measured pixel map,
  // shown by the virtual projector onto the object.
  const rig::VirtualWorld& world = v.world();
  auto as_is = compensation::camera_to_projector(target, measured->map);
  if (!as_is) {
    Status s = as_is.status();
    return s.prefix("compensation report: ");
  }
  const cv::Mat& projector = *as_is;
  sim::VirtualRig scene(world, render::SceneObject(v.scene().mesh, v.scene().layout, v.scene().appearance));
  // Where the object was when the frame of that target was shown.
  scene.set_pose(v.sim().pose_at(stage->target_display_ns()));
  for (std::size_t k = 0; k < v.further_meshes().size(); ++k) {
    const std::size_t index =
        scene.add_object(render::SceneObject(v.further_meshes()[k], v.layouts()[k + 1], v.scene().appearance));
    scene.set_pose(index, v.further_pose_at(k, stage->target_display_ns()));
  }
  auto camera = sim::RgbCapture::create(world, 23);
  if (!camera) return camera.status();
  cv::Mat before(world.rgb.height, world.rgb.width, CV_8UC3);
  sim::RgbCaptureStats stats;
  FABMARK_TRY(camera->capture(scene.surface(sim::CameraId::rgb), eval::kBaseColour, projector, before, stats));

  // Crop to the object, with a margin, the same for the three.
  const cv::Mat mask = object_mask(target);
  cv::Rect crop = cv::boundingRect(mask);
  if (crop.empty()) return Status::error(ErrorCode::not_found, "compensation report: the target shows no object");
  constexpr int kMargin = 24;
  crop = cv::Rect(crop.x - kMargin, crop.y - kMargin, crop.width + 2 * kMargin, crop.height + 2 * kMargin) &
         cv::Rect(0, 0, target.cols, target.rows);
  CompensationPictures out;
  out.uncompensated_error = mean_error(before(crop), target(crop), mask(crop));
  out.compensated_error = mean_error(after(crop), target(crop), mask(crop));
  char a[64], b[64];
  std::snprintf(a, sizeof a, "error %.1f of 255", out.uncompensated_error);
  std::snprintf(b, sizeof b, "error %.1f of 255", out.compensated_error);
  std::vector<cv::Mat> panels{
      captioned(target(crop), "target: the texture chosen", "(the model at the estimated pose)"),
      captioned(before(crop), std::string("projected as it is: ") + a, "(no compensation: the markers show)"),
      captioned(after(crop), std::string("compensated: ") + b, "(the appliance's last RGB frame)")};
  cv::Mat side;
  cv::hconcat(panels, side);
  FABMARK_TRY(image::write_image(dir + "/compensation.png", side));

  const auto log = stage->error_log();
  const std::vector<float> errors(log.begin(), log.end());
  FABMARK_TRY(image::write_image(
      dir + "/compensation_error.png",
      plot_series(errors, "compensation error per RGB frame (mean |capture - target|)", "of 255", camera_rate_hz)));
  return out;
}

}  // namespace fabmark::cli
