// SPDX-License-Identifier: MIT
// One closed-loop compensation step (paper eq. (5) with the eq. (4) update) for the
// paper rig's 1280x800 projector from a 1280x960 capture, on one core. Three loads:
// the whole frame on a surface (the worst case: a wall filling the view), the cone
// at 700 mm (the region of interest is its silhouette's bounds), and the whole
// frame with A kept in the model-space atlas.
#include <benchmark/benchmark.h>

#include <cmath>
#include <span>
#include <vector>

#include "app/compensation/compensator.hpp"
#include "app/compensation/target_appearance.hpp"
#include "app/geometry/primitives.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"
#include "tests/unit/compensation/synthetic_rig.hpp"

namespace {

using namespace fabmark;

// A scene in the RGB camera's view with the capture the rig would record after a
// few iterations, so the step sees realistic data (smooth A, a few clamped pixels).
struct Scene {
  render::SurfaceBuffer surface;
  cv::Mat target, distance, keys, capture;
  cv::Rect roi;
  std::vector<compensation::ColumnSpan> rows;  // per projector row, as surface_roi gives them
};

struct Setup {
  rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  compensation::PixelMap map;
  compensation::ColourMixing mixing;
  cv::Mat projector;

  Setup() {
    map = compensation::testing::geometric_map(rig);
    mixing = compensation::testing::plane_mixing(rig);
    projector = cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3);
  }

  void prepare(Scene& scene) {
    const auto& sb = scene.surface;
    const compensation::ModelView view{sb.width, sb.height, sb.triangle, sb.distance, sb.point_model, sb.normal_cam};
    compensation::SurfaceKeying keying{Eigen::Vector3f::Constant(-128.f), 0.25f};
    (void)compensation::render_target(view, rig.rgb, {}, keying, scene.target, scene.distance, scene.keys);
    scene.rows.resize(static_cast<std::size_t>(map.projector_height));
    scene.roi = compensation::surface_roi(scene.distance, map.projector_of_camera, map.projector_width, scene.rows);
    auto comp = compensation::Compensator::create(map, mixing, compensation::CompensatorOptions{});
    auto camera = sim::RgbCapture::create(rig, 1);
    scene.capture.create(rig.rgb.height, rig.rgb.width, CV_8UC3);
    compensation::StepStats stats;
    sim::RgbCaptureStats cs;
    for (int t = 0; t < 3; ++t) {
      (void)comp->step(
          {t == 0 ? cv::Mat() : scene.capture, scene.target, scene.distance, scene.keys, scene.roi, cv::Mat(), {}, {}},
          projector, stats);
      (void)camera->capture(sb, Eigen::Vector3f(0.95f, 0.93f, 0.9f), projector, scene.capture, cs);
    }
  }
};

Setup& setup() {
  static Setup* s = new Setup();
  return *s;
}

// `rows`: pass the scene's row spans (as the appliance does) or let the step scan for them.
void run(benchmark::State& state, const Scene& scene, compensation::ReflectanceAtlas* atlas,
         compensation::kernel::Path path = compensation::kernel::best_path(), bool rows = true) {
  Setup& s = setup();
  auto comp = compensation::Compensator::create(s.map, s.mixing, compensation::CompensatorOptions{});
  if (!comp) std::abort();
  if (!comp->set_kernel_path(path)) {
    state.SkipWithError("kernel path not available on this CPU");
    return;
  }
  comp->set_atlas(atlas);
  compensation::StepStats stats;
  const std::span<const compensation::ColumnSpan> spans =
      rows ? std::span<const compensation::ColumnSpan>(scene.rows) : std::span<const compensation::ColumnSpan>();
  const compensation::CompensationFrame frame{scene.capture, scene.target, scene.distance, scene.keys,
                                              scene.roi,     cv::Mat(),    spans,          {}};
  // The first step has no capture yet; time the steady state.
  (void)comp->step({cv::Mat(), scene.target, scene.distance, scene.keys, scene.roi, cv::Mat(), {}, {}}, s.projector,
                   stats);
  for (auto _ : state) {
    if (!comp->step(frame, s.projector, stats)) std::abort();
    benchmark::DoNotOptimize(s.projector.data);
  }
  state.counters["lit_pixels"] = stats.lit;
  state.counters["clamped"] = stats.clamped;
  state.counters["roi_pixels"] = scene.roi.area();
}

// A wall at 700 mm filling the view, 0.3 disks (markers) every 40 mm on 0.9.
const Scene& wall() {
  static const Scene* scene = [] {
    Setup& st = setup();
    auto* sc = new Scene;
    sc->surface.resize(st.rig.rgb.width, st.rig.rgb.height);
    auto& s = sc->surface;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const auto i = static_cast<std::size_t>(y * s.width + x);
        const Eigen::Vector3d r = *st.rig.rgb.ray(Eigen::Vector2d(x, y));
        const Eigen::Vector3f p = (r * (700.0 / r.z())).cast<float>();
        s.triangle[i] = 0;
        s.depth[i] = 700.f;
        s.distance[i] = static_cast<float>(700.0 / r.z());
        s.point_model[i] = p;
        s.normal_cam[i] = Eigen::Vector3f(0, 0, -1);
        s.cos_incidence[i] = static_cast<float>(r.z());
        const float fx = std::fmod(p.x() + 2000.f, 40.f) - 20.f, fy = std::fmod(p.y() + 2000.f, 40.f) - 20.f;
        s.albedo_visible[i] = fx * fx + fy * fy < 30.f ? 0.3f : 0.9f;
      }
    }
    st.prepare(*sc);
    return sc;
  }();
  return *scene;
}

const Scene& cone() {
  static const Scene* scene = [] {
    Setup& st = setup();
    auto* sc = new Scene;
    const auto mesh = geometry::make_cone();
    sim::VirtualRig vr(st.rig, render::SceneObject(mesh, sim::cone_test_layout(mesh), markers::Appearance::naive));
    Eigen::Matrix3d up;
    up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    const geometry::RigidTransform model_to_rgb{up, Eigen::Vector3d(0, 0, 700) - up * Eigen::Vector3d(0, 0, 50)};
    vr.set_pose(st.rig.rgb_from_left.inverse() * model_to_rgb);
    sc->surface = vr.surface(sim::CameraId::rgb);
    st.prepare(*sc);
    return sc;
  }();
  return *scene;
}

void BM_CompensationStepFullFrame(benchmark::State& state) { run(state, wall(), nullptr); }
BENCHMARK(BM_CompensationStepFullFrame)->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);

void BM_CompensationStepFullFrameAtlas(benchmark::State& state) {
  static compensation::ReflectanceAtlas atlas(22);
  run(state, wall(), &atlas);
}
BENCHMARK(BM_CompensationStepFullFrameAtlas)->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);

void BM_CompensationStepCone700mm(benchmark::State& state) { run(state, cone(), nullptr); }
BENCHMARK(BM_CompensationStepCone700mm)->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);

// The same without the row spans: the step scans each row in from the roi's sides.
void BM_CompensationStepCone700mmScanRows(benchmark::State& state) {
  run(state, cone(), nullptr, compensation::kernel::best_path(), false);
}
BENCHMARK(BM_CompensationStepCone700mmScanRows)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true);

// The 4-lane path (SSE2 here; NEON on the aarch64 appliance) where the CPU would
// otherwise take the 8-lane AVX2 one.
void BM_CompensationStepCone700mmPortable(benchmark::State& state) {
  run(state, cone(), nullptr, compensation::kernel::Path::portable);
}
BENCHMARK(BM_CompensationStepCone700mmPortable)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true);

// Every lane alone (the reference the vector paths are tested against): its ratio
// to the portable path, in the same process, is what the vectors buy on this CPU
// (x86-64 natively, or arm64 under qemu-aarch64, where NEON is emulated too).
void BM_CompensationStepCone700mmSingleLane(benchmark::State& state) {
  run(state, cone(), nullptr, compensation::kernel::Path::single_lane);
}
BENCHMARK(BM_CompensationStepCone700mmSingleLane)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true);

}  // namespace
