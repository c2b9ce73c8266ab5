// SPDX-License-Identifier: MIT
// Virtual rig speed: one IR stereo pair of the bunny (paper size) at 1280x960 with
// noise, on one core; the placement optimiser renders thousands of these. The
// surface pass and the imaging pass are also timed alone to show where time goes.
#include <benchmark/benchmark.h>

#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"

namespace {

using namespace fabmark;

sim::VirtualRig& bunny_rig() {
  static sim::VirtualRig* rig = [] {
    const auto desc = rig::VirtualWorld::paper_default();
    auto mesh = sim::load_object("bunny");
    if (!mesh) std::abort();
    auto* r = new sim::VirtualRig(desc, render::SceneObject(*mesh, {}, markers::Appearance::naive));
    geometry::RigidTransform pose;
    pose.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI, 0, 0));
    pose.t = desc.working_centre_left;
    r->set_pose(pose);
    return r;
  }();
  return *rig;
}

void BM_IrStereoPairBunny(benchmark::State& state) {
  sim::VirtualRig& rig = bunny_rig();
  cv::Mat left, right;
  const auto pose = rig.pose();
  std::uint64_t seed = 0;
  for (auto _ : state) {
    rig.set_pose(pose);  // forces the surfaces to be rendered again
    rig.render_ir_pair(true, ++seed, left, right);
    benchmark::DoNotOptimize(left.data);
  }
}
BENCHMARK(BM_IrStereoPairBunny)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_SurfacePassOneCamera(benchmark::State& state) {
  sim::VirtualRig& rig = bunny_rig();
  const auto pose = rig.pose();
  for (auto _ : state) {
    rig.set_pose(pose);
    benchmark::DoNotOptimize(rig.surface(sim::CameraId::ir_left).depth.data());
  }
}
BENCHMARK(BM_SurfacePassOneCamera)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_ImagingPassOneCamera(benchmark::State& state) {
  sim::VirtualRig& rig = bunny_rig();
  cv::Mat out;
  std::uint64_t seed = 0;
  (void)rig.surface(sim::CameraId::ir_left);
  for (auto _ : state) {
    rig.render_ir(sim::CameraId::ir_left, true, ++seed, out);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_ImagingPassOneCamera)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
