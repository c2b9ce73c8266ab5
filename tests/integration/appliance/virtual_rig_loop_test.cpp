// SPDX-License-Identifier: MIT
// The appliance end to end on the virtual rig: the real registration and
// projection stages in the real loop over simulated devices. Proves the
// steady state allocates nothing (the simulator's own rendering, which stands in
// for the sensors, is exempt) and that the poses it tracks are right.
#include <gtest/gtest.h>

#include <atomic>

#include "app/markers/spread.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/sim_devices.hpp"

namespace fabmark {
namespace {

// Records the tracked poses' error against the simulator's truth, in fixed memory.
class ScoredTracker final : public pipeline::PoseStage {
 public:
  ScoredTracker(pipeline::PoseStage& inner, const sim::SimRig& sim, const markers::MarkerLayout& layout)
      : inner_(inner), sim_(sim), layout_(layout) {}
  pipeline::PoseSample track(const pipeline::FramePair& f) override {
    pipeline::PoseSample s = inner_.track(f);
    ++pairs;
    if (s.state == pipeline::TrackState::tracking) {
      const geometry::RigidTransform truth = sim_.pose_at(f.left.exposure_start_ns), est = s.pose();
      double sum = 0;
      for (const auto& m : layout_.markers) sum += (est.apply(m.centre) - truth.apply(m.centre)).norm();
      const double e = sum / static_cast<double>(layout_.markers.size());
      worst_mm = std::max(worst_mm, e);
      sum_mm += e;
      ++tracked;
    }
    return s;
  }
  int pairs = 0, tracked = 0;
  double worst_mm = 0, sum_mm = 0;

 private:
  pipeline::PoseStage& inner_;
  const sim::SimRig& sim_;
  const markers::MarkerLayout& layout_;
};

TEST(ApplianceOnVirtualRig, TracksTheMovingConeWithoutAllocatingOver1000Frames) {
  const rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  auto scene = sim::default_scene(rig);
  ASSERT_TRUE(scene.is_ok());
  auto layout = markers::spread_markers(scene->mesh, "cone", markers::SpreadConfig{});
  ASSERT_TRUE(layout.is_ok()) << layout.status().message();
  scene->trajectory.amplitude_mm = Eigen::Vector3d(20, 10, 15);
  scene->trajectory.spin_rad_per_s = 0.2;
  // Real time at the rig's 60 Hz: 1040 frames are 17 s; the IR pairs arrive as fast
  // as this machine renders them (exposures it cannot render are dropped frames).
  sim::SimRig sim(rig, render::SceneObject(scene->mesh, *layout, markers::Appearance::naive), scene->trajectory, true,
                  3);
  pipeline::RegistrationStage registration(rig.ir, *layout);
  ScoredTracker tracker(registration, sim, *layout);
  pipeline::CrosshairStage projection(rig.projector, rig.rgb_from_left, *layout);
  pipeline::ApplianceConfig config;
  config.realtime = false;
  config.allocation_window_start = 30;
  config.allocation_window_frames = 1000;
  pipeline::Appliance app(sim.rig(), tracker, projection, config);
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 1040).is_ok());
  EXPECT_EQ(app.stats().frames_presented, 1040u);
  EXPECT_GT(tracker.pairs, 5);
  EXPECT_GT(tracker.tracked, tracker.pairs / 2);
  // Issue 4's target for the naive cone is 0.5 mm mean marker error; no tracked
  // pose may be off by more than 2 mm anywhere on the layout.
  EXPECT_LT(tracker.sum_mm / std::max(1, tracker.tracked), 0.5);
  EXPECT_LT(tracker.worst_mm, 2.0);
  EXPECT_EQ(app.stats().steady_state_allocations, 0);
}

}  // namespace
}  // namespace fabmark
