// SPDX-License-Identifier: MIT
// The detector on rendered charts: centre accuracy (px) per appearance, rejection
// of blobs that are not markers, and robustness to uneven illumination.
#include "app/markers/detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/markers/marker_chart.hpp"

namespace fabmark::markers {
namespace {

// A grid of markers, each tilted differently, 450-550 mm from the camera.
std::vector<MarkerPlacement> tilted_grid(double size_mm, int cols, int rows) {
  std::vector<MarkerPlacement> out;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      MarkerPlacement m;
      m.centre = {(c - 0.5 * (cols - 1)) * 40.0, (r - 0.5 * (rows - 1)) * 40.0, 450.0 + 25.0 * ((r + c) % 5)};
      const double tilt = 0.9 * ((r * cols + c) % 7) / 6.0;  // up to ~52 degrees
      const double spin = 0.7 * (r * cols + c);
      const Eigen::Matrix3d R =
          geometry::rotation_from_axis_angle(Eigen::Vector3d(std::cos(spin), std::sin(spin), 0) * tilt) *
          geometry::rotation_from_axis_angle(Eigen::Vector3d::UnitZ() * spin);
      m.normal = R * Eigen::Vector3d(0, 0, -1);
      m.tangent = R * Eigen::Vector3d(1, 0, 0);
      m.size = size_mm;
      out.push_back(m);
    }
  }
  return out;
}

struct Accuracy {
  int found = 0;
  int spurious = 0;
  double mean_px = 0;
  double max_px = 0;
};

Accuracy measure(const geometry::PinholeCamera& cam, const std::vector<MarkerPlacement>& markers,
                 std::span<const MarkerDetection> dets) {
  Accuracy a;
  for (const auto& d : dets) {
    double best = 1e9;
    for (const auto& m : markers) best = std::min(best, (*cam.project(m.centre) - d.centre).norm());
    if (best > 2.0) {
      ++a.spurious;
      continue;
    }
    ++a.found;
    a.mean_px += best;
    a.max_px = std::max(a.max_px, best);
  }
  if (a.found > 0) a.mean_px /= a.found;
  return a;
}

geometry::PinholeCamera test_camera() {
  geometry::PinholeCamera cam;
  cam.fx = cam.fy = 1400;
  cam.width = 640;
  cam.height = 480;
  cam.cx = 319.5;
  cam.cy = 239.5;
  return cam;
}

TEST(MarkerDetector, NaiveCentresAreSubTenthPixel) {
  const auto cam = test_camera();
  const auto markers = tilted_grid(10, 5, 4);
  const MarkerTexture texture(kNaiveMarkerReflectance, 0);
  cv::Mat img;
  render_marker_chart(cam, markers, texture, {}, img);
  MarkerDetector det({}, cam.width, cam.height);
  det.detect(img);  // warm-up: the timings below are a steady frame's
  const auto a = measure(cam, markers, det.detect(img));
  const auto& t = det.timings();
  std::printf("stages ms: background %.3f binarise %.3f contours %.3f rings %.3f (corners %.3f)\n", t.background,
              t.binarise, t.contours, t.rings, t.corners);
  std::printf("naive: found %d/%zu spurious %d mean %.4f px max %.4f px (%.2f ms)\n", a.found, markers.size(),
              a.spurious, a.mean_px, a.max_px, det.timings().total());
  EXPECT_EQ(a.found, static_cast<int>(markers.size()));
  EXPECT_EQ(a.spurious, 0);
  EXPECT_LT(a.mean_px, 0.1);
  EXPECT_LT(a.max_px, 0.25);
}

TEST(MarkerDetector, SmoothingCentresAreSubTenthPixel) {
  const auto cam = test_camera();
  const auto markers = tilted_grid(10, 5, 4);
  const MarkerTexture texture(kNaiveMarkerReflectance, 0.03);
  cv::Mat img;
  render_marker_chart(cam, markers, texture, {}, img);
  MarkerDetector det({}, cam.width, cam.height);
  const auto a = measure(cam, markers, det.detect(img));
  std::printf("smoothing: found %d/%zu spurious %d mean %.4f px max %.4f px\n", a.found, markers.size(), a.spurious,
              a.mean_px, a.max_px);
  EXPECT_EQ(a.found, static_cast<int>(markers.size()));
  EXPECT_EQ(a.spurious, 0);
  EXPECT_LT(a.mean_px, 0.1);
}

TEST(MarkerDetector, CoveringLikeLowContrastBlur) {
  const auto cam = test_camera();
  const auto markers = tilted_grid(10, 5, 4);
  const MarkerTexture texture(kNaiveMarkerReflectance, 0);
  ChartLighting light;
  light.contrast = 0.55;
  light.blur_sigma_px = 1.3;
  cv::Mat img;
  render_marker_chart(cam, markers, texture, light, img);
  MarkerDetector det({}, cam.width, cam.height);
  const auto a = measure(cam, markers, det.detect(img));
  std::printf("covering-like: found %d/%zu spurious %d mean %.4f px max %.4f px\n", a.found, markers.size(), a.spurious,
              a.mean_px, a.max_px);
  const auto& n = det.counts();
  std::printf("counts: with hole %d shape %d hole %d corner %d accepted %d\n", n.with_hole, n.shape, n.hole, n.corner,
              n.accepted);
  // Contrast 0.55 x 0.7 and sigma 1.3 px: the most tilted rings (52 degrees) break.
  EXPECT_GE(a.found, static_cast<int>(markers.size()) - 2);
  EXPECT_EQ(a.spurious, 0);
  EXPECT_LT(a.mean_px, 0.15);
}

TEST(MarkerDetector, RejectsBlobsThatAreNotMarkers) {
  const auto cam = test_camera();
  const MarkerTexture texture(kNaiveMarkerReflectance, 0);
  cv::Mat img;
  render_marker_chart(cam, {}, texture, {}, img);
  // A filled disk, a plain ring (no corner), a square frame, a checkerboard patch without ring, a line.
  cv::circle(img, {80, 80}, 12, cv::Scalar(60), cv::FILLED, cv::LINE_AA);
  cv::circle(img, {200, 80}, 12, cv::Scalar(60), 3, cv::LINE_AA);
  cv::rectangle(img, cv::Rect(300, 60, 26, 26), cv::Scalar(60), 3);
  cv::rectangle(img, cv::Rect(400, 60, 10, 10), cv::Scalar(60), cv::FILLED);
  cv::rectangle(img, cv::Rect(410, 70, 10, 10), cv::Scalar(60), cv::FILLED);
  cv::line(img, {50, 300}, {600, 320}, cv::Scalar(60), 3, cv::LINE_AA);
  MarkerDetector det({}, cam.width, cam.height);
  EXPECT_EQ(det.detect(img).size(), 0u);
}

TEST(MarkerDetector, RegionsFindTheSameCentres) {
  const auto cam = test_camera();
  const auto markers = tilted_grid(10, 5, 4);
  const MarkerTexture texture(kNaiveMarkerReflectance, 0);
  cv::Mat img;
  render_marker_chart(cam, markers, texture, {}, img);
  MarkerDetector det({}, cam.width, cam.height);
  std::vector<cv::Rect> rois;
  for (const auto& m : markers) {
    const auto p = *cam.project(m.centre);
    rois.emplace_back(static_cast<int>(p.x()) - 25, static_cast<int>(p.y()) - 25, 50, 50);
  }
  const auto dets = det.detect_in(img, rois);
  const auto a = measure(cam, markers, dets);
  EXPECT_EQ(a.found, static_cast<int>(markers.size()));
  EXPECT_LT(a.mean_px, 0.1);
}

}  // namespace
}  // namespace fabmark::markers
