// SPDX-License-Identifier: MIT
// Registration speed on one core: detect + stereo + identify + pose for one
// 1280x960 IR stereo pair from the virtual rig showing ~20 markers (a 100 mm ball
// carrying 40 evenly spread 10 mm markers, half of them facing the pair), from
// scratch and on the tracking fast path; and, for scale, AprilTag 3 (tag36h11, one
// thread, decimation 1 and 2) finding 20 tags in a 1280x960 image of the same kind
// (printed 77/255 on white, uneven light, blur, noise). Targets: < 3 ms from
// scratch, < 1 ms tracking. Run pinned: taskset -c 0 registration_bench.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "app/geometry/primitives.hpp"
#include "app/markers/spread.hpp"
#include "app/registration/registration.hpp"
#include "app/sim/virtual_rig.hpp"
#include "platform/allocation_counter.hpp"

#ifdef FABMARK_HAVE_APRILTAG
#include <apriltag.h>
#include <tag36h11.h>
#endif

namespace {

using namespace fabmark;

struct Frame {
  rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  markers::MarkerLayout layout;
  cv::Mat left, right;
};

const Frame& ball_frame() {
  static const Frame* frame = [] {
    auto* f = new Frame;
    const auto ball = geometry::make_ball();
    markers::SpreadConfig c;
    c.markers = 40;
    c.size_mm = 10;
    c.surface.exclude_underside = false;
    auto layout = markers::spread_markers(ball, "ball", c);
    if (!layout) std::abort();
    f->layout = *layout;
    sim::VirtualRig world(f->rig, render::SceneObject(ball, f->layout, markers::Appearance::naive));
    world.set_pose({geometry::rotation_from_axis_angle(Eigen::Vector3d(0.4, 0.3, 0.2)), f->rig.working_centre_left});
    world.render_ir_pair(true, 7, f->left, f->right);
    return f;
  }();
  return *frame;
}

void report(benchmark::State& state, const registration::Registration& reg) {
  const auto& e = reg.last();
  state.counters["detections_left"] = e.detections_left;
  state.counters["markers_used"] = static_cast<double>(reg.markers_used().size());
  state.counters["reprojection_px"] = e.reprojection_px;
  state.counters["detect_ms"] = e.timings.detect;
  state.counters["stereo_ms"] = e.timings.stereo;
  state.counters["identify_ms"] = e.timings.identify;
  state.counters["refine_ms"] = e.timings.refine;
  if (e.status != registration::PoseStatus::ok) state.SkipWithError("no pose");
}

void BM_RegistrationFromScratch(benchmark::State& state) {
  const Frame& f = ball_frame();
  registration::Registration reg(f.rig.ir, f.layout, {});
  reg.estimate(f.left, f.right);  // warm-up: buffers reach their working size
  for (auto _ : state) benchmark::DoNotOptimize(reg.estimate(f.left, f.right).pose.t.x());
  AllocationCounter::start();
  reg.estimate(f.left, f.right);
  state.counters["allocations_per_frame"] = static_cast<double>(AllocationCounter::stop());
  report(state, reg);
}
BENCHMARK(BM_RegistrationFromScratch)->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_RegistrationTracking(benchmark::State& state) {
  const Frame& f = ball_frame();
  registration::Registration reg(f.rig.ir, f.layout, {});
  reg.process(f.left, f.right);
  reg.process(f.left, f.right);
  for (auto _ : state) benchmark::DoNotOptimize(reg.process(f.left, f.right).pose.t.x());
  AllocationCounter::start();
  reg.process(f.left, f.right);
  state.counters["allocations_per_frame"] = static_cast<double>(AllocationCounter::stop());
  report(state, reg);
  if (!reg.last().tracked) state.SkipWithError("fell back to full identification");
}
BENCHMARK(BM_RegistrationTracking)->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_DetectOneImage(benchmark::State& state) {
  const Frame& f = ball_frame();
  markers::MarkerDetector det({}, f.left.cols, f.left.rows);
  det.detect(f.left);
  for (auto _ : state) benchmark::DoNotOptimize(det.detect(f.left).size());
  const auto& t = det.timings();
  state.counters["background_ms"] = t.background;
  state.counters["binarise_ms"] = t.binarise;
  state.counters["contours_ms"] = t.contours;
  state.counters["rings_ms"] = t.rings;
  state.counters["detections"] = static_cast<double>(det.detect(f.left).size());
}
BENCHMARK(BM_DetectOneImage)->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);

#ifdef FABMARK_HAVE_APRILTAG

// 20 tag36h11 tags (ids 0..19) drawn from the family's code bits, the way
// AprilTag lays them out: a white outer ring of cells, the black border, the data
// bits at (bit_x, bit_y) from the border's corner; 4.5 px per cell (45 px tags,
// the size of our rings at 500 mm), slightly rotated, on the same lighting.
cv::Mat tag_image() {
  apriltag_family_t* tf = tag36h11_create();
  cv::Mat reflectance(960, 1280, CV_32F, cv::Scalar(1.0));
  const int n = tf->total_width;
  for (int id = 0; id < 20; ++id) {
    cv::Mat cells(n, n, CV_32F, cv::Scalar(0.302));  // 77/255: the printed dark
    const int white = tf->width_at_border + (tf->reversed_border ? 0 : 2);
    const int w0 = (n - white) / 2;
    for (int i = 0; i < white; ++i) {
      cells.at<float>(w0, w0 + i) = cells.at<float>(w0 + white - 1, w0 + i) = 1.0f;
      cells.at<float>(w0 + i, w0) = cells.at<float>(w0 + i, w0 + white - 1) = 1.0f;
    }
    const int b0 = (n - tf->width_at_border) / 2;
    const std::uint64_t code = tf->codes[id];
    for (std::uint32_t i = 0; i < tf->nbits; ++i) {
      if (code & (std::uint64_t{1} << (tf->nbits - i - 1))) {
        cells.at<float>(static_cast<int>(tf->bit_y[i]) + b0, static_cast<int>(tf->bit_x[i]) + b0) = 1.0f;
      }
    }
    const double cell_px = 4.5, angle = 0.15 * (id % 5) - 0.3;
    const cv::Point2d centre(160 + 240 * (id % 5), 150 + 220 * (id / 5));
    // Pixel -> cell coordinates (inverse rotation), nearest cell, 4x4 supersampled.
    const double c = std::cos(angle), s = std::sin(angle), half = n * cell_px / 2;
    for (int y = static_cast<int>(centre.y - 40); y <= centre.y + 40; ++y) {
      for (int x = static_cast<int>(centre.x - 40); x <= centre.x + 40; ++x) {
        double sum = 0;
        for (int k = 0; k < 16; ++k) {
          const double dx = x + (k % 4 + 0.5) / 4 - 0.5 - centre.x, dy = y + (k / 4 + 0.5) / 4 - 0.5 - centre.y;
          const double u = (c * dx + s * dy + half) / cell_px, v = (-s * dx + c * dy + half) / cell_px;
          const bool inside = u >= 0 && v >= 0 && u < n && v < n;
          sum += inside ? cells.at<float>(static_cast<int>(v), static_cast<int>(u)) : 1.0f;
        }
        reflectance.at<float>(y, x) = static_cast<float>(sum / 16);
      }
    }
  }
  tag36h11_destroy(tf);
  cv::Mat light(960, 1280, CV_32F);
  for (int y = 0; y < 960; ++y)
    for (int x = 0; x < 1280; ++x)
      light.at<float>(y, x) = static_cast<float>(210 * (1.15 - 0.3 * x / 1280.0) * (1 - 0.1 * y / 960.0));
  cv::Mat img = light.mul(reflectance);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
  cv::Mat noise(img.size(), CV_32F);
  cv::RNG(3).fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  img += noise;
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

struct AprilTag {
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  explicit AprilTag(float decimate) {
    apriltag_detector_add_family(detector, family);
    detector->quad_decimate = decimate;
    detector->nthreads = 1;
  }
  ~AprilTag() {
    apriltag_detector_destroy(detector);
    tag36h11_destroy(family);
  }
  int detect(const cv::Mat& img) {
    image_u8_t im{img.cols, img.rows, static_cast<int32_t>(img.step), const_cast<std::uint8_t*>(img.data)};
    zarray_t* found = apriltag_detector_detect(detector, &im);
    const int n = zarray_size(found);
    apriltag_detections_destroy(found);
    return n;
  }
};

const cv::Mat& tags() {
  static const cv::Mat img = tag_image();
  return img;
}

void BM_AprilTag36h11(benchmark::State& state) {
  AprilTag at(static_cast<float>(state.range(0)));
  int n = 0;
  for (auto _ : state) n = at.detect(tags());
  state.counters["tags"] = n;
  if (n != 20) state.SkipWithError("AprilTag did not find all 20 tags");
}
BENCHMARK(BM_AprilTag36h11)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("decimate")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// Median of `runs` timings of f(), milliseconds.
template <typename F>
double median_ms(int runs, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + runs / 2, t.end());
  return t[static_cast<std::size_t>(runs / 2)];
}

// Our full stereo registration (two images) over AprilTag's detection in one image.
void BM_RatioOursOverAprilTag(benchmark::State& state) {
  const Frame& f = ball_frame();
  registration::Registration reg(f.rig.ir, f.layout, {});
  AprilTag d1(1), d2(2);
  for (auto _ : state) {
    const double ours = median_ms(15, [&] { reg.estimate(f.left, f.right); });
    const double track = median_ms(15, [&] { reg.process(f.left, f.right); });
    const double a1 = median_ms(5, [&] { d1.detect(tags()); });
    const double a2 = median_ms(5, [&] { d2.detect(tags()); });
    state.counters["ours_ms"] = ours;
    state.counters["tracking_ms"] = track;
    state.counters["apriltag_d1_ms"] = a1;
    state.counters["apriltag_d2_ms"] = a2;
    state.counters["ours_over_d1"] = ours / a1;
    state.counters["ours_over_d2"] = ours / a2;
  }
}
BENCHMARK(BM_RatioOursOverAprilTag)->Unit(benchmark::kMillisecond)->Iterations(1);

#endif

}  // namespace
