// SPDX-License-Identifier: MIT
// One closed-loop compensation step (paper eq. (5) with the eq. (4) update) for the
// paper rig's 1280x800 projector from a 1280x960 capture, on one core. Three loads:
// the whole frame on a surface (the worst case: a wall filling the view), the cone
// at 700 mm (the region of interest is its silhouette's bounds), and the whole
// frame with A kept in the model-space atlas.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "app/compensation/compensator.hpp"
#include "app/compensation/target_appearance.hpp"
#include "app/geometry/primitives.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/virtual_rig.hpp"

namespace {

using namespace fabmark;

struct Setup {
  sim::RigDescription rig = sim::RigDescription::paper_default();
  compensation::PixelMap map;
  compensation::ColourMixing mixing;
  cv::Mat target, capture, distance, keys, projector;

  Setup() {
    map.camera_width = rig.rgb.width;
    map.camera_height = rig.rgb.height;
    map.projector_width = rig.projector.width;
    map.projector_height = rig.projector.height;
    const auto n = static_cast<std::size_t>(rig.rgb.width * rig.rgb.height);
    map.projector_of_camera.assign(n, -1);
    for (int y = 0; y < rig.rgb.height; ++y) {
      for (int x = 0; x < rig.rgb.width; ++x) {
        const auto p = rig.projector.project(*rig.rgb.ray(Eigen::Vector2d(x, y)));
        const long u = std::lround(p->x()), v = std::lround(p->y());
        if (u < 0 || v < 0 || u >= rig.projector.width || v >= rig.projector.height) continue;
        map.projector_of_camera[static_cast<std::size_t>(y * rig.rgb.width + x)] =
            static_cast<std::int32_t>(v * rig.projector.width + u);
      }
    }
    compensation::build_inverse(map);
    mixing.width = rig.rgb.width;
    mixing.height = rig.rgb.height;
    mixing.plane_distance_mm = 1000;
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> jitter(0.9f, 1.1f);
    mixing.V.resize(n);
    for (auto& V : mixing.V) V = rig.radiometry.V.cast<float>() * jitter(rng);
    mixing.E.assign(n, rig.radiometry.E.cast<float>());
    mixing.distance_mm.assign(n, 1000.f);
    mixing.valid.assign(n, 1);
    target.create(rig.rgb.height, rig.rgb.width, CV_8UC3);
    capture.create(rig.rgb.height, rig.rgb.width, CV_8UC3);
    cv::randu(target, 20, 150);
    cv::randu(capture, 10, 200);
    distance = cv::Mat(rig.rgb.height, rig.rgb.width, CV_32F, cv::Scalar(700.f));
    keys.create(rig.rgb.height, rig.rgb.width, CV_32S);
    for (std::size_t i = 0; i < n; ++i) keys.ptr<std::int32_t>()[i] = static_cast<std::int32_t>(1 + i / 3);
    projector = cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3);
  }
};

Setup& setup() {
  static Setup* s = new Setup();
  return *s;
}

void run(benchmark::State& state, const compensation::CompensationFrame& frame, compensation::ReflectanceAtlas* atlas) {
  Setup& s = setup();
  auto comp = compensation::Compensator::create(s.map, s.mixing, compensation::CompensatorOptions{});
  if (!comp) std::abort();
  comp->set_atlas(atlas);
  compensation::StepStats stats;
  // The first step has no capture yet; time the steady state.
  (void)comp->step({cv::Mat(), frame.target, frame.distance_mm, frame.surface_key, frame.roi, cv::Mat()}, s.projector, stats);
  for (auto _ : state) {
    if (!comp->step(frame, s.projector, stats)) std::abort();
    benchmark::DoNotOptimize(s.projector.data);
  }
  state.counters["lit_pixels"] = stats.lit;
}

void BM_CompensationStepFullFrame(benchmark::State& state) {
  Setup& s = setup();
  run(state, {s.capture, s.target, s.distance, s.keys, cv::Rect(), cv::Mat()}, nullptr);
}
BENCHMARK(BM_CompensationStepFullFrame)->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);

void BM_CompensationStepFullFrameAtlas(benchmark::State& state) {
  Setup& s = setup();
  static compensation::ReflectanceAtlas atlas(21);
  run(state, {s.capture, s.target, s.distance, s.keys, cv::Rect(), cv::Mat()}, &atlas);
}
BENCHMARK(BM_CompensationStepFullFrameAtlas)->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);

void BM_CompensationStepCone700mm(benchmark::State& state) {
  Setup& s = setup();
  static const auto inputs = [] {
    Setup& st = setup();
    const auto cone = geometry::make_cone();
    sim::VirtualRig vr(st.rig, sim::SceneObject(cone, sim::cone_test_layout(cone), markers::Appearance::naive));
    Eigen::Matrix3d up;
    up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    const geometry::RigidTransform model_to_rgb{up, Eigen::Vector3d(0, 0, 700) - up * Eigen::Vector3d(0, 0, 50)};
    vr.set_pose(st.rig.rgb_from_left.inverse() * model_to_rgb);
    const auto& sb = vr.surface(sim::CameraId::rgb);
    compensation::ModelView view{sb.width, sb.height, sb.triangle, sb.distance, sb.point_model, sb.normal_cam};
    struct Out {
      cv::Mat target, distance, keys;
      cv::Rect roi;
    } o;
    (void)compensation::render_target(view, st.rig.rgb, {}, {}, o.target, o.distance, o.keys);
    o.roi = compensation::surface_roi(o.distance, st.map.projector_of_camera, st.map.projector_width);
    return o;
  }();
  run(state, {s.capture, inputs.target, inputs.distance, inputs.keys, inputs.roi, cv::Mat()}, nullptr);
  state.counters["roi_pixels"] = inputs.roi.area();
}
BENCHMARK(BM_CompensationStepCone700mm)->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);

}  // namespace
