// SPDX-License-Identifier: MIT
// The real-time loop against fake and mocked devices: stage order and hand-offs,
// each fault behaviour, clean shutdown.
#include "app/pipeline/appliance.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hal/fake/fake_camera.hpp"
#include "hal/fake/fake_projector.hpp"
#include "hal/fake/fake_strobe.hpp"

namespace fabmark::pipeline {
namespace {

using ::testing::_;
using ::testing::AtLeast;
using ::testing::Invoke;

constexpr hal::CameraMode kMode{16, 8, hal::PixelFormat::grey, 1.0 / 60};

std::vector<std::vector<std::byte>> images() {
  std::vector<std::vector<std::byte>> im(3, std::vector<std::byte>(16 * 8));
  for (std::size_t i = 0; i < im.size(); ++i) im[i][0] = static_cast<std::byte>(i + 1);
  return im;
}

class MockPoseStage : public PoseStage {
 public:
  MOCK_METHOD(PoseSample, track, (const FramePair& frames), (override));
};

class MockProjectionStage : public ProjectionStage {
 public:
  MOCK_METHOD(void, project, (const PoseSample& pose, bool neutral, const hal::BackBuffer& out), (override));
  MOCK_METHOD(void, observe, (const hal::FrameView& rgb), (override));
};

PoseSample tracked_at(double x) {
  PoseSample p;
  p.state = TrackState::tracking;
  p.t[0] = x;
  p.markers = 5;
  return p;
}

ApplianceConfig test_config() {
  ApplianceConfig c;
  c.realtime = false;  // tests run unprivileged and share the CPUs
  c.hold_pose_s = 0.02;
  return c;
}

// A camera that can be unplugged and plugged back from the test thread.
class FlakyCamera final : public hal::Camera {
 public:
  FlakyCamera() : inner_(kMode, images()) {}
  [[nodiscard]] hal::CameraMode mode() const override { return inner_.mode(); }
  Status start() override {
    ++starts_;
    if (lost_.load()) return Status::error(ErrorCode::device_lost, "flaky: still unplugged");
    return inner_.start();
  }
  Status stop() override { return inner_.stop(); }
  Result<hal::FrameView> wait(MonoNs deadline) override {
    if (lost_.load()) return Status::error(ErrorCode::device_lost, "flaky: unplugged");
    return inner_.wait(deadline);
  }
  void release(const hal::FrameView& f) override { inner_.release(f); }
  std::atomic<bool> lost_{false};
  std::atomic<int> starts_{0};

 private:
  hal::FakeCamera inner_;
};

TEST(Appliance, RefusedRealtimeSettingsAreReportedPerThreadWhileItRuns) {
  // The only request each thread makes is its CPU (no SCHED_FIFO, no mlockall:
  // tests share the machine). CPU 1023 exists on no test machine, so the kernel
  // refuses the capture thread's (EINVAL) and grants the processing thread's CPU 0.
  hal::FakeCamera left(kMode, images()), right(kMode, images());
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({8, 4, 1000}, 2, true);
  MockPoseStage tracker;
  MockProjectionStage projection;
  EXPECT_CALL(tracker, track(_)).WillRepeatedly(Invoke([](const FramePair& f) { return tracked_at(f.index); }));
  EXPECT_CALL(projection, project(_, _, _)).Times(AtLeast(1));
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  ApplianceConfig config = test_config();
  config.realtime = true;
  config.capture_rt = RealtimeConfig{0, 1023, false, 0};
  config.process_rt = RealtimeConfig{0, 0, false, 0};
  Appliance app(rig, tracker, projection, config);
  char refused[200] = "untouched";
  EXPECT_FALSE(app.realtime_refusals(refused, sizeof refused));  // before the threads ran
  EXPECT_STREQ(refused, "untouched");
  std::atomic<bool> stop{false};
  std::string seen_while_running;
  std::thread watcher([&] {
    // What a supervisor polls while the loop runs (both threads apply their
    // settings first thing, so this ends at the latest when run() has).
    while (!app.realtime_refusals(refused, sizeof refused)) std::this_thread::yield();
    seen_while_running = refused;
  });
  const Status ran = app.run(stop, 20);
  watcher.join();
  ASSERT_TRUE(ran.is_ok()) << ran.c_str();
  const std::string expected = "capture: affinity to CPU 1023: Invalid argument";
  EXPECT_EQ(seen_while_running, expected);
  EXPECT_EQ(std::string(app.stats().realtime_note), expected);
}

TEST(Appliance, TracksThenProjectsEachFrameAndHandsBackEverySlot) {
  hal::FakeCamera left(kMode, images()), right(kMode, images());
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({8, 4, 1000}, 2, true);
  MockPoseStage tracker;
  MockProjectionStage projection;
  std::vector<std::uint32_t> tracked_pairs;
  EXPECT_CALL(tracker, track(_)).Times(AtLeast(1)).WillRepeatedly(Invoke([&](const FramePair& f) {
    // Both frames of a pair come from the same exposure index.
    EXPECT_EQ(f.left.sequence, f.right.sequence);
    EXPECT_TRUE(f.left.valid() && f.right.valid());
    tracked_pairs.push_back(f.index);
    return tracked_at(f.index);
  }));
  int projected = 0;
  bool seen_tracking = false;
  EXPECT_CALL(projection, project(_, _, _))
      .Times(50)
      .WillRepeatedly(Invoke([&](const PoseSample& p, bool neutral, const hal::BackBuffer& out) {
        // Neutral only until the first pair has been tracked (boot), never after.
        if (seen_tracking) {
          EXPECT_FALSE(neutral);
          EXPECT_TRUE(p.state == TrackState::tracking || p.state == TrackState::held);
        }
        seen_tracking = seen_tracking || p.state == TrackState::tracking;
        out.pixels[0] = static_cast<std::byte>(++projected);
      }));
  EXPECT_CALL(projection, observe(_)).Times(0);  // no RGB camera in this rig
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  Appliance app(rig, tracker, projection, test_config());
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 50).is_ok());
  EXPECT_TRUE(seen_tracking);
  EXPECT_EQ(app.stats().frames_presented, 50u);
  EXPECT_EQ(projector.presents(), 50);
  EXPECT_EQ(projector.front_pixels()[0], static_cast<std::byte>(50));
  // Pairs are processed in capture order, never twice.
  for (std::size_t i = 1; i < tracked_pairs.size(); ++i) EXPECT_GT(tracked_pairs[i], tracked_pairs[i - 1]);
  EXPECT_GE(strobe.arms(), app.stats().pairs_captured);
  EXPECT_EQ(left.slots_in_use(), 0);
  EXPECT_EQ(right.slots_in_use(), 0);
  PoseSample latest;
  ASSERT_TRUE(app.latest_pose(latest));
  EXPECT_EQ(latest.markers, 5);
}

TEST(Appliance, LateOrMissingFramesAreSkippedAndCounted) {
  hal::FakeCamera left(kMode, images()), right(kMode, images());
  left.fail_next(7, ErrorCode::timeout);
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({8, 4, 1000}, 2, true);
  MockPoseStage tracker;
  MockProjectionStage projection;
  ON_CALL(tracker, track(_)).WillByDefault(Invoke([](const FramePair& f) { return tracked_at(f.index); }));
  EXPECT_CALL(tracker, track(_)).Times(AtLeast(1));
  EXPECT_CALL(projection, project(_, _, _)).Times(30);
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  Appliance app(rig, tracker, projection, test_config());
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 30).is_ok());
  EXPECT_GE(app.stats().frames_missed, 7u);
  EXPECT_EQ(app.stats().frames_presented, 30u);
}

TEST(Appliance, LostCameraIsReopenedWhileThePoseIsHeldThenANeutralFrameIsShown) {
  FlakyCamera left;
  hal::FakeCamera right(kMode, images());
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({8, 4, 1000}, 2, true);
  MockPoseStage tracker;
  MockProjectionStage projection;
  ON_CALL(tracker, track(_)).WillByDefault(Invoke([](const FramePair& f) { return tracked_at(f.index); }));
  EXPECT_CALL(tracker, track(_)).Times(AtLeast(1));
  std::atomic<int> tracking{0}, held{0}, neutral{0};
  // Neutral frames also show before the first pair is tracked (many on a slow
  // machine: under qemu-aarch64 more than five), so the outage's are counted from
  // the unplug on.
  int neutral_at_unplug = 0;
  bool unplugged = false;
  std::atomic<bool> replugged{false};
  ON_CALL(projection, project(_, _, _))
      .WillByDefault(Invoke([&](const PoseSample& p, bool is_neutral, const hal::BackBuffer&) {
        if (is_neutral)
          ++neutral;
        else if (p.state == TrackState::held)
          ++held;
        else
          ++tracking;
        // Unplug once tracking is established, plug back after neutral frames showed.
        if (!unplugged && tracking.load() == 20) {
          unplugged = true;
          neutral_at_unplug = neutral.load();
          left.lost_ = true;
        }
        if (unplugged && !replugged.load() && neutral.load() >= neutral_at_unplug + 5) {
          replugged = true;
          left.lost_ = false;
        }
      }));
  EXPECT_CALL(projection, project(_, _, _)).Times(AtLeast(1));
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  ApplianceConfig config = test_config();
  config.retry_backoff_min_s = 0.001;
  config.retry_backoff_max_s = 0.004;
  Appliance app(rig, tracker, projection, config);
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    // A guard, not a timing assertion: give up after 30 s so a regression fails
    // with the counts below instead of hanging.
    const MonoNs give_up = monotonic_now_ns() + 30'000'000'000;
    while ((!replugged.load() || tracking.load() < 40) && monotonic_now_ns() < give_up) std::this_thread::yield();
    stop = true;
  });
  ASSERT_TRUE(app.run(stop).is_ok());
  stopper.join();
  EXPECT_GE(held.load(), 1);                         // the last pose was kept through the outage...
  EXPECT_GE(neutral.load() - neutral_at_unplug, 5);  // ...then the hold time ran out
  EXPECT_GE(app.stats().camera_recoveries, 1u);
  EXPECT_EQ(app.camera_recoveries(), app.stats().camera_recoveries);
  // The supervisor is told which camera was lost and the driver's reason.
  CameraFault fault;
  std::uint64_t version = 0;
  ASSERT_TRUE(app.latest_camera_fault(fault, &version));
  EXPECT_GE(version, 1u);
  EXPECT_STREQ(fault.camera, "IR-left");
  EXPECT_NE(std::string(fault.message).find("flaky: "), std::string::npos) << fault.message;
  EXPECT_GE(left.starts_.load(), 3);  // retried while unplugged
  EXPECT_GE(tracking.load(), 40);     // and tracking came back
}

TEST(Appliance, LostProjectorEndsTheRunWithDeviceLost) {
  hal::FakeCamera left(kMode, images()), right(kMode, images());
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({8, 4, 1000}, 2, true);
  projector.lose_device();
  ::testing::NiceMock<MockPoseStage> tracker;
  ::testing::NiceMock<MockProjectionStage> projection;
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  Appliance app(rig, tracker, projection, test_config());
  std::atomic<bool> stop{false};
  const Status s = app.run(stop);
  EXPECT_EQ(s.code(), ErrorCode::device_lost);
  EXPECT_EQ(left.slots_in_use(), 0);
}

TEST(Appliance, StopRequestFinishesTheFrameAndReturnsOk) {
  hal::FakeCamera left(kMode, images()), right(kMode, images());
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({8, 4, 1000}, 2, true);
  ::testing::NiceMock<MockPoseStage> tracker;
  ON_CALL(tracker, track(_)).WillByDefault(Invoke([](const FramePair& f) { return tracked_at(f.index); }));
  std::atomic<int> frames{0};
  ::testing::NiceMock<MockProjectionStage> projection;
  ON_CALL(projection, project(_, _, _)).WillByDefault(Invoke([&](const PoseSample&, bool, const hal::BackBuffer&) {
    ++frames;
  }));
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  Appliance app(rig, tracker, projection, test_config());
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    while (frames.load() < 10) std::this_thread::yield();
    stop = true;
  });
  EXPECT_TRUE(app.run(stop).is_ok());
  stopper.join();
  // Every projected frame was presented: the stop did not cut a frame in half.
  EXPECT_EQ(static_cast<int>(app.stats().frames_presented), frames.load());
  EXPECT_EQ(projector.presents(), frames.load());
}

// An RGB camera that has a frame on every third look, and records how long each
// look would have been allowed to wait.
class SometimesRgbCamera final : public hal::Camera {
 public:
  SometimesRgbCamera() : inner_(kMode, images()) {}
  [[nodiscard]] hal::CameraMode mode() const override { return inner_.mode(); }
  Status start() override { return inner_.start(); }
  Status stop() override { return inner_.stop(); }
  Result<hal::FrameView> wait(MonoNs deadline) override {
    longest_wait = std::max(longest_wait, deadline - monotonic_now_ns());
    if (++looks % 3 != 0) return Status::error(ErrorCode::timeout, "no frame yet");
    ++delivered;
    return inner_.wait(deadline + 1'000'000'000);
  }
  void release(const hal::FrameView& f) override { inner_.release(f); }
  MonoNs longest_wait = -1'000'000'000;
  int looks = 0, delivered = 0;

 private:
  hal::FakeCamera inner_;
};

class CountingProjection final : public ProjectionStage {
 public:
  explicit CountingProjection(const hal::Projector& projector) : projector_(projector) {}
  void project(const PoseSample&, bool, const hal::BackBuffer&) override { ++projected; }
  void observe(const hal::FrameView& rgb) override { observed += rgb.valid() ? 1 : 0; }
  void presented(MonoNs vblank_ns) override {
    ++shown;
    // The vblank handed over is the one the projector reports for the frame just presented.
    matching += vblank_ns == projector_.last_vblank_ns() ? 1 : 0;
  }
  int projected = 0, observed = 0, shown = 0, matching = 0;

 private:
  const hal::Projector& projector_;
};

// The appliance over two fake IR cameras, a strobe, a projector and `rgb`, with a
// tracker that always finds a pose and a projection stage that counts.
struct RigWithRgb {
  explicit RigWithRgb(hal::Camera& rgb)
      : projection(projector),
        app(hal::Rig{&left, &right, &rgb, &strobe, &projector}, tracker, projection, test_config()) {
    EXPECT_CALL(tracker, track(_)).WillRepeatedly(Invoke([](const FramePair& f) { return tracked_at(f.index); }));
  }
  Status run(std::uint64_t frames) {
    const std::atomic<bool> stop{false};
    return app.run(stop, frames);
  }
  hal::FakeCamera left{kMode, images()}, right{kMode, images()};
  hal::FakeStrobe strobe;
  hal::FakeProjector projector{{8, 4, 1000}, 2, true};
  MockPoseStage tracker;
  CountingProjection projection;
  Appliance app;
};

TEST(Appliance, TheRgbCameraIsNeverWaitedForAndEachFrameTellsTheStageItsVblank) {
  SometimesRgbCamera rgb;
  RigWithRgb rig(rgb);
  ASSERT_TRUE(rig.run(60).is_ok());
  const CountingProjection& projection = rig.projection;
  const Appliance& app = rig.app;
  EXPECT_EQ(projection.projected, 60);
  EXPECT_EQ(projection.shown, 60);
  EXPECT_EQ(projection.matching, 60);
  // Each look at the camera had a deadline no later than when it was made.
  EXPECT_LE(rgb.longest_wait, 0);
  EXPECT_GE(rgb.looks, 60);
  EXPECT_EQ(projection.observed, rgb.delivered);
  EXPECT_EQ(app.stats().rgb_frames, static_cast<std::uint64_t>(rgb.delivered));
  EXPECT_GE(rgb.delivered, 60 / 3);
}

// An RGB camera unplugged from its 10th look to its 30th: its driver says
// device_lost on each of them (as V4l2Camera does while it reopens), then delivers.
class UnpluggedRgbCamera final : public hal::Camera {
 public:
  UnpluggedRgbCamera() : inner_(kMode, images()) {}
  [[nodiscard]] hal::CameraMode mode() const override { return inner_.mode(); }
  Status start() override { return inner_.start(); }
  Status stop() override { return inner_.stop(); }
  Result<hal::FrameView> wait(MonoNs deadline) override {
    ++looks;
    if (looks >= 10 && looks < 30)
      return Status::error(ErrorCode::device_lost, "/dev/video4: unplugged (look %d)", looks);
    if (looks % 2 == 0) return Status::error(ErrorCode::timeout, "no frame yet");
    return inner_.wait(deadline + 1'000'000'000);
  }
  void release(const hal::FrameView& f) override { inner_.release(f); }
  int looks = 0;

 private:
  hal::FakeCamera inner_;
};

TEST(Appliance, TheRgbCamerasLossIsPublishedOnceAndItsReturnTimed) {
  UnpluggedRgbCamera rgb;
  RigWithRgb rig(rgb);
  ASSERT_TRUE(rig.run(60).is_ok());
  const Appliance& app = rig.app;
  // The projection never waited for the camera, lost or not.
  EXPECT_EQ(rig.projection.shown, 60);
  ASSERT_GE(rgb.looks, 40);
  CameraFault fault;
  std::uint64_t version = 0;
  ASSERT_TRUE(app.latest_rgb_fault(fault, &version));
  EXPECT_EQ(version, 1u);  // 20 looks said device_lost: one outage, told once
  EXPECT_STREQ(fault.camera, "RGB");
  EXPECT_STREQ(fault.message, "/dev/video4: unplugged (look 10)");
  EXPECT_GT(app.rgb_back_after_loss_ns(), fault.at_ns);  // frames came after it
  // The IR cameras' mailbox is not the RGB camera's.
  EXPECT_FALSE(app.latest_camera_fault(fault));
}

}  // namespace
}  // namespace fabmark::pipeline

namespace fabmark::pipeline {
namespace {

// Stages that do real per-frame work on the frames without allocating: sums the
// pixels (track) and fills the back buffer (project).
class SumStage final : public PoseStage {
 public:
  PoseSample track(const FramePair& f) override {
    std::uint64_t sum = 0;
    for (std::byte b : f.left.pixels) sum += static_cast<std::uint8_t>(b);
    PoseSample p;
    p.state = TrackState::tracking;
    p.t[0] = static_cast<double>(sum);
    return p;
  }
};
class FillStage final : public ProjectionStage {
 public:
  void project(const PoseSample& p, bool, const hal::BackBuffer& out) override {
    std::memset(out.pixels.data(), static_cast<int>(p.t[0]) & 0xff, out.pixels.size());
  }
  void observe(const hal::FrameView&) override {}
};

// Fake devices for a loop that runs as fast as the fake projector flips (4 kHz),
// with heap allocations counted over frames [start, start + frames).
struct CountedLoop {
  hal::FakeCamera left{kMode, images()}, right{kMode, images()};
  hal::FakeStrobe strobe;
  hal::FakeProjector projector{{64, 32, 4000}, 2, true};
  [[nodiscard]] hal::Rig rig() { return hal::Rig{&left, &right, nullptr, &strobe, &projector}; }
  static ApplianceConfig config(std::uint64_t start, std::uint64_t frames) {
    ApplianceConfig c = test_config();
    c.allocation_window_start = start;
    c.allocation_window_frames = frames;
    return c;
  }
};

TEST(Appliance, SteadyStateLoopMakesNoHeapAllocationOver1000Frames) {
  CountedLoop devices;
  SumStage tracker;
  FillStage projection;
  Appliance app(devices.rig(), tracker, projection, CountedLoop::config(50, 1000));
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 1060).is_ok());
  EXPECT_GT(app.stats().pairs_captured, 100u);
  EXPECT_EQ(app.stats().steady_state_allocations, 0);
}

// Two objects: the first is tracked on every pair, the second loses its markers
// for the pairs in [60, 140). Each is held on its own (the first is never held or
// lost for the second's sake), the projection stage is handed both every frame,
// latest_poses() holds both, and the loop allocates nothing meanwhile.
class TwoObjectStage final : public PoseStage {
 public:
  PoseSample track(const FramePair& f) override { return tracked_at(f.index); }
  [[nodiscard]] std::size_t objects() const noexcept override { return 2; }
  void track_objects(const FramePair& f, std::span<PoseSample> out) override {
    out[0] = tracked_at(f.index);
    out[1] = f.index >= 60 && f.index < 140 ? PoseSample{} : tracked_at(1000.0 + f.index);
  }
};
class TwoObjectRecorder final : public ProjectionStage {
 public:
  TwoObjectRecorder() { frames_.reserve(4000); }
  void project(const PoseSample&, bool, const hal::BackBuffer&) override { ++single_calls_; }
  void project_objects(std::span<const PoseSample> poses, bool neutral, const hal::BackBuffer&) override {
    if (frames_.size() < frames_.capacity())
      frames_.push_back({poses.size(), poses[0].state, poses.size() > 1 ? poses[1].state : TrackState::lost, neutral});
  }
  void observe(const hal::FrameView&) override {}
  struct Frame {
    std::size_t objects;
    TrackState first, second;
    bool neutral;
  };
  std::vector<Frame> frames_;
  int single_calls_ = 0;
};

TEST(Appliance, SeveralObjectsAreHeldEachOnItsOwnAndAllDrawnInOneFrame) {
  CountedLoop devices;
  TwoObjectStage tracker;
  TwoObjectRecorder projection;
  Appliance app(devices.rig(), tracker, projection, CountedLoop::config(30, 400));
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 460).is_ok());
  EXPECT_EQ(projection.single_calls_, 0);
  int held_second = 0, lost_second = 0, first_not_shown = 0;
  bool seen = false;
  for (const auto& f : projection.frames_) {
    EXPECT_EQ(f.objects, 2u);
    seen = seen || f.first == TrackState::tracking;
    if (!seen) continue;  // boot: before the first pair
    EXPECT_FALSE(f.neutral);
    first_not_shown += f.first == TrackState::tracking || f.first == TrackState::held ? 0 : 1;
    held_second += f.second == TrackState::held ? 1 : 0;
    lost_second += f.second == TrackState::lost ? 1 : 0;
  }
  EXPECT_EQ(first_not_shown, 0);
  // 80 pairs without the second object, held for hold_pose_s (20 ms) and then
  // not drawn: frames of both kinds.
  EXPECT_GT(held_second, 0);
  EXPECT_GT(lost_second, 0);
  const ApplianceStats& st = app.stats();
  EXPECT_GT(st.objects_tracked[0], st.objects_tracked[1]);
  EXPECT_GT(st.objects_tracked[1], 0u);
  EXPECT_EQ(st.tracked, st.objects_tracked[0]);  // a frame with any object tracked
  ObjectPoses latest;
  ASSERT_TRUE(app.latest_poses(latest));
  EXPECT_EQ(latest.count, 2u);
  EXPECT_EQ(st.steady_state_allocations, 0);
}

// The control page's thumbnails cost the loop no allocation either: a live view
// copying at every frame (period 0), with a reader taking them as fast as it can
// (the page's server thread, here allocation-free too, so the whole-process
// count is the loop's).
TEST(Appliance, LiveThumbnailsAtEveryFrameMakeNoHeapAllocation) {
  hal::FakeCamera left(kMode, images()), right(kMode, images());
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({64, 32, 4000}, 2, true);
  SumStage tracker;
  FillStage projection;
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  ApplianceConfig config = test_config();
  config.allocation_window_start = 50;
  config.allocation_window_frames = 500;
  Appliance app(rig, tracker, projection, config);
  LiveView live(0.0);
  app.set_live_view(&live);
  auto ir = std::make_unique<Thumbnail>(), shown = std::make_unique<Thumbnail>();
  std::atomic<bool> stop{false}, reading{true};
  std::uint64_t taken = 0;
  std::thread reader([&] {
    while (reading.load()) taken += (live.ir(*ir) ? 1 : 0) + (live.projector(*shown) ? 1 : 0);
  });
  const Status ran = app.run(stop, 560);
  reading = false;
  reader.join();
  ASSERT_TRUE(ran.is_ok());
  EXPECT_EQ(app.stats().steady_state_allocations, 0);
  EXPECT_GT(taken, 0u);
  // A 64 x 32 projector frame fits a thumbnail whole (step 1).
  EXPECT_EQ(shown->width, 64);
  EXPECT_EQ(shown->height, 32);
  EXPECT_EQ(ir->channels, 1);
}

// A tracker that reports an object moving at a constant 100 mm/s along x, its
// pose stamped with the pair's exposure; and a projection that keeps what it got.
class MovingObject final : public PoseStage {
 public:
  static constexpr double kSpeedMmPerNs = 100e-9;
  PoseSample track(const FramePair& f) override {
    PoseSample p;
    p.state = TrackState::tracking;
    p.exposure_ns = f.left.exposure_start_ns;
    p.t[0] = kSpeedMmPerNs * static_cast<double>(p.exposure_ns);
    return p;
  }
};
class KeepPoses final : public ProjectionStage {
 public:
  explicit KeepPoses(const hal::Projector& projector) : projector_(projector) { poses.reserve(200); }
  void project(const PoseSample& p, bool neutral, const hal::BackBuffer&) override {
    kept_last_ = !neutral && poses.size() < poses.capacity();
    if (kept_last_) poses.push_back({p, projector_.last_vblank_ns(), 0});
  }
  void presented(MonoNs vblank_ns) override {
    if (kept_last_) poses.back().shown_from = vblank_ns;
  }
  void observe(const hal::FrameView&) override {}
  struct Kept {
    PoseSample pose;
    MonoNs vblank_before;  // the projector's last vblank when the frame was drawn
    MonoNs shown_from;     // the vblank it was shown from
  };
  std::vector<Kept> poses;

 private:
  const hal::Projector& projector_;
  bool kept_last_ = false;
};

// A frame is lit from the vblank it is shown from for one period: its pose is
// predicted to the middle of that period (PoseSample::display_ns).
TEST(Appliance, EachPoseIsPredictedToTheMiddleOfThePeriodThatShowsIt) {
  // Paced cameras and projector: exposures and vblanks on the one monotonic clock.
  constexpr hal::CameraMode mode{16, 8, hal::PixelFormat::grey, 1.0 / 250};
  hal::FakeCamera left(mode, images(), 4, true), right(mode, images(), 4, true);
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({64, 32, 250}, 2, true);
  MovingObject tracker;
  KeepPoses projection(projector);
  hal::Rig rig{&left, &right, nullptr, &strobe, &projector};
  ApplianceConfig config = test_config();
  config.frame_rate_hz = 250;
  Appliance app(rig, tracker, projection, config);
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 150).is_ok());
  int predicted = 0;
  // The frames that must be predicted whatever the machine's load: those drawn once
  // the predictor has seen two measurements no further apart than its max_gap_s
  // (counted from the exposures the frames show; the predictor may have seen more,
  // which can only add predictions). On a loaded machine (the TSan build beside a
  // build) pairs arrive late and this is fewer than the frames, but never wrong.
  constexpr MonoNs kPeriod = 4'000'000;  // 250 Hz
  int must_predict = 0, measurements = 0, on_time = 0;
  MonoNs last_exposure = 0;
  const auto max_gap_ns = static_cast<MonoNs>(config.prediction.max_gap_s * 1e9);
  for (const auto& k : projection.poses) {
    const PoseSample& p = k.pose;
    if (p.exposure_ns != last_exposure) {
      if (measurements > 0 && p.exposure_ns - last_exposure > max_gap_ns) measurements = 0;
      ++measurements;
      last_exposure = p.exposure_ns;
    }
    if (measurements >= 2) ++must_predict;
    // Shown after it was exposed, and after the vblank before the frame was drawn.
    EXPECT_GT(p.display_ns, p.exposure_ns);
    EXPECT_GT(p.display_ns, k.vblank_before);
    // Planned for half a period after the vblank the loop expects to show it from.
    // The fake's vblank is when its sleep woke (microseconds after the grid, up to
    // a scheduler slice under load): within a quarter period of that counts; a late
    // frame is shown from another vblank and is not counted.
    on_time += k.shown_from != 0 && std::abs(p.display_ns - k.shown_from - kPeriod / 2) < kPeriod / 4 ? 1 : 0;
    if (!p.predicted) continue;
    ++predicted;
    // On a constant velocity the prediction is where the object is at display time
    // (up to the filter's rounding: 1e-6 mm), not where it was exposed.
    EXPECT_NEAR(p.t[0], MovingObject::kSpeedMmPerNs * static_cast<double>(p.display_ns), 1e-6);
  }
  EXPECT_GE(predicted, must_predict);
  EXPECT_GT(predicted, 0);  // 150 frames at 250 Hz: several pairs within max_gap_s
  // Of 150 frames some are shown when planned, half a period before display_ns
  // (drawn for the vblank itself, as before, this would be none).
  EXPECT_GT(on_time, 0);
  std::printf("%d of %zu frames shown from the planned vblank\n", on_time, projection.poses.size());

  config.predict = false;
  KeepPoses plain(projector);
  Appliance unpredicted(rig, tracker, plain, config);
  ASSERT_TRUE(unpredicted.run(stop, 50).is_ok());
  for (const auto& k : plain.poses) {
    EXPECT_FALSE(k.pose.predicted);
    EXPECT_GT(k.pose.display_ns, k.pose.exposure_ns);
    EXPECT_NEAR(k.pose.t[0], MovingObject::kSpeedMmPerNs * static_cast<double>(k.pose.exposure_ns), 1e-9);
  }
}

}  // namespace
}  // namespace fabmark::pipeline
