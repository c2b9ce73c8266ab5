// SPDX-License-Identifier: MIT
// The hardware rig over the drivers' fakes: a devices section opened as the
// daemon opens it (two V4L2 cameras, the gpiod strobe, the DRM projector), the
// appliance's loop run on it, and no heap allocation in its steady state: every
// frame dequeues and requeues V4L2 buffers, arms the strobe and flips a page.
#include "app/cli/hardware_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <ctime>
#include <deque>
#include <vector>

#include "app/pipeline/appliance.hpp"
#include "platform/clock.hpp"
#include "tests/unit/drivers/fake_v4l2.hpp"

namespace fabmark::cli {
namespace {

using drivers::drm::AtomicPipe;
using drivers::drm::DumbBuffer;
using drivers::drm::FlipEvent;
using drivers::drm::KmsConnector;
using drivers::drm::KmsCrtc;
using drivers::drm::KmsEncoder;
using drivers::drm::KmsResources;

constexpr int kCardFd = 500;
constexpr int kRightFdOffset = 100;

// Two fake cameras and a fake card behind one Sys, told apart by path and fd.
// Time is the real monotonic clock (the loop's deadlines are real); the camera
// fakes deliver a frame at each poll.
class RigSys final : public drivers::Sys {
 public:
  RigSys() {
    left.path = "/dev/video0";
    right.path = "/dev/video2";
    card_memory.reserve(4);  // the projector's buffers, mapped at start-up
  }
  int open(const char* path, int flags) override {
    if (std::strcmp(path, "/dev/dri/card0") == 0) return kCardFd;
    if (std::strcmp(path, right.path.c_str()) == 0) {
      const int fd = right.open(path, flags);
      return fd < 0 ? fd : fd + kRightFdOffset;
    }
    return left.open(path, flags);
  }
  int close(int fd) override { return fd == kCardFd ? 0 : route(fd).close(local(fd)); }
  int ioctl(int fd, unsigned long request, void* arg) override {
    return fd == kCardFd ? 0 : route(fd).ioctl(local(fd), request, arg);
  }
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override {
    if (fds[0].fd == kCardFd) {  // readable; FakeKms decides whether a flip completed
      const timespec ts{0, 100'000};
      nanosleep(&ts, nullptr);
      fds[0].revents = POLLIN;
      return 1;
    }
    pollfd p = fds[0];
    p.fd = local(p.fd);
    const int r = route(fds[0].fd).poll(&p, count, timeout_ms);
    fds[0].revents = p.revents;
    return r;
  }
  ssize_t read(int fd, void* buffer, std::size_t size) override { return route(fd).read(local(fd), buffer, size); }
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override {
    if (fd == kCardFd) {
      card_memory.emplace_back(length);
      return card_memory.back().data();
    }
    return route(fd).mmap(length, prot, flags, local(fd), offset);
  }
  int munmap(void* address, std::size_t length) override {
    for (const auto& m : card_memory)
      if (m.data() == address) return 0;
    return (left.munmap(address, length) == 0 || right.munmap(address, length) == 0) ? 0 : -1;
  }
  MonoNs now_ns() override { return monotonic_now_ns(); }
  void sleep_until_ns(MonoNs when_ns) override {
    while (monotonic_now_ns() < when_ns) {
    }
  }

  drivers::test::FakeV4l2 left, right;
  std::vector<std::vector<std::byte>> card_memory;

 private:
  drivers::Sys& route(int fd) { return fd >= kRightFdOffset ? static_cast<drivers::Sys&>(right) : left; }
  static int local(int fd) { return fd >= kRightFdOffset ? fd - kRightFdOffset : fd; }
};

// Two GPIO lines that remember their level.
class FakeLines final : public drivers::gpiod::GpioLines {
 public:
  Result<int> request_output(const drivers::gpiod::LineSpec&, const char*) override { return next_++; }
  Status set_value(int handle, int value) override {
    if (handle < 0 || handle >= 2) return Status::error(ErrorCode::invalid_argument, "fake lines: handle %d", handle);
    levels[handle] = value;
    ++edges;
    return Status::ok();
  }
  void release(int) override {}
  int levels[2] = {0, 0};
  std::uint64_t edges = 0;

 private:
  int next_ = 0;
};

// One connector (640x480 at 240 Hz) on one CRTC; a legacy flip completes at the
// next vblank of a real-time 240 Hz grid.
class FakeKms final : public drivers::drm::KmsDevice {
 public:
  Status open(const char*) override {
    open_ = true;
    return Status::ok();
  }
  void close() noexcept override { open_ = false; }
  [[nodiscard]] int fd() const override { return open_ ? kCardFd : -1; }
  [[nodiscard]] const char* path() const override { return "/dev/dri/card0"; }
  Result<std::uint64_t> get_cap(std::uint64_t) override { return std::uint64_t{1}; }
  Result<KmsResources> resources() override { return KmsResources{{31}, {30}, {40}}; }
  Result<KmsConnector> connector(std::uint32_t) override {
    KmsConnector c;
    c.id = 31;
    c.type = DRM_MODE_CONNECTOR_HDMIA;
    c.type_id = 1;
    c.connected = true;
    c.encoder_id = 30;
    c.encoders = {30};
    drmModeModeInfo m{};
    m.hdisplay = 640;
    m.vdisplay = 480;
    m.htotal = 800;
    m.vtotal = 525;
    m.clock = 100800;  // kHz: 100.8 MHz / (800 x 525) = 240 Hz
    m.vrefresh = 240;
    m.type = DRM_MODE_TYPE_PREFERRED;
    std::snprintf(m.name, sizeof m.name, "640x480");
    c.modes = {m};
    return c;
  }
  Result<KmsEncoder> encoder(std::uint32_t) override { return KmsEncoder{30, 40, 0x1}; }
  Result<KmsCrtc> crtc(std::uint32_t) override { return KmsCrtc{40, 7, 0, 0, false, {}}; }
  Result<DumbBuffer> create_dumb(std::uint32_t w, std::uint32_t h) override {
    return DumbBuffer{++handles_, w * 4, static_cast<std::uint64_t>(w) * 4 * h};
  }
  Result<std::uint64_t> map_dumb(std::uint32_t handle) override { return std::uint64_t{handle} << 20; }
  void destroy_dumb(std::uint32_t) noexcept override {}
  Result<std::uint32_t> add_fb(std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t handle) override {
    return 100 + handle;
  }
  void remove_fb(std::uint32_t) noexcept override {}
  Status set_crtc(std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, const std::uint32_t*, int,
                  const drmModeModeInfo*) override {
    return Status::ok();
  }
  Status page_flip(std::uint32_t, std::uint32_t, std::uint64_t user_data) override {
    pending_ = user_data;
    has_pending_ = true;
    due_ = std::max(monotonic_now_ns(), last_vblank_ + kPeriodNs);
    ++flips;
    return Status::ok();
  }
  Status enable_atomic() override { return Status::error(ErrorCode::unsupported, "fake card: legacy only"); }
  Result<AtomicPipe> atomic_pipe(std::uint32_t, std::uint32_t) override {
    return Status::error(ErrorCode::unsupported, "fake card: legacy only");
  }
  Status atomic_commit(const AtomicPipe&, std::uint32_t, const drmModeModeInfo*, std::uint64_t) override {
    return Status::error(ErrorCode::unsupported, "fake card: legacy only");
  }
  Result<int> read_flips(FlipEvent* out, int capacity) override {
    const MonoNs now = monotonic_now_ns();
    if (!has_pending_ || capacity < 1 || now < due_) return 0;
    has_pending_ = false;
    last_vblank_ = now;
    out[0] = FlipEvent{40, ++sequence_, now, pending_};
    return 1;
  }
  std::uint64_t flips = 0;

 private:
  bool open_ = false;
  std::uint32_t handles_ = 0;
  bool has_pending_ = false;
  std::uint64_t pending_ = 0;
  std::uint32_t sequence_ = 0;
  static constexpr MonoNs kPeriodNs = 1'000'000'000 / 240;
  MonoNs due_ = 0;
  MonoNs last_vblank_ = 0;
};

rig::RigDevices devices() {
  rig::RigDevices d;
  d.ir_left = rig::CameraDevice{"/dev/video0", "", "", -1, {64, 32, hal::PixelFormat::grey, 1.0 / 240}, 4, {}, {}};
  d.ir_right = rig::CameraDevice{"/dev/video2", "", "", -1, {64, 32, hal::PixelFormat::grey, 1.0 / 240}, 4, {}, {}};
  d.strobe = rig::StrobeDevice{"gpiochip0", "ir", -1, false, "trigger", -1, rig::TriggerMode::external, 0.2, 0.0};
  d.projector = rig::ProjectorDevice{"/dev/dri/card0", "", 640, 480, 240, 2, true};
  return d;
}

// Stages that touch every pixel they are given and allocate nothing.
class SumStage final : public pipeline::PoseStage {
 public:
  pipeline::PoseSample track(const pipeline::FramePair& f) override {
    std::uint64_t sum = 0;
    for (std::byte b : f.left.pixels) sum += static_cast<std::uint8_t>(b);
    pipeline::PoseSample s;
    s.state = pipeline::TrackState::tracking;
    s.markers = static_cast<int>(sum % 7);
    return s;
  }
};
class FillStage final : public pipeline::ProjectionStage {
 public:
  void project(const pipeline::PoseSample& pose, bool, const hal::BackBuffer& out) override {
    for (int y = 0; y < out.height; ++y)
      std::memset(out.line(y), pose.markers, static_cast<std::size_t>(out.width) * 4);
  }
  void observe(const hal::FrameView&) override {}
};

TEST(HardwareRig, OpensTheDevicesSectionAndSaysWhatItOpened) {
  RigSys sys;
  FakeLines lines;
  FakeKms kms;
  auto r = HardwareRig::open(devices(), "rig.yaml", HardwareRigNeeds{}, sys, lines, kms);
  ASSERT_TRUE(r.is_ok()) << r.status().message();
  const hal::Rig rig = (*r)->rig();
  EXPECT_TRUE(rig.ir_left && rig.ir_right && rig.ir && rig.out);
  EXPECT_EQ(rig.rgb, nullptr);
  EXPECT_EQ((*r)->projector()->mode().width, 640);
  const std::string& s = (*r)->summary();
  EXPECT_NE(s.find("ir_left   /dev/video0 (fake sensor) 64x32 GREY"), std::string::npos) << s;
  EXPECT_NE(s.find("cameras triggered"), std::string::npos) << s;
  EXPECT_NE(s.find("projector /dev/dri/card0 640x480@240.00 Hz"), std::string::npos) << s;
}

TEST(HardwareRig, MissingAndFailingDevicesAreNamed) {
  RigSys sys;
  FakeLines lines;
  FakeKms kms;
  rig::RigDevices d = devices();
  d.rgb = d.ir_left;
  d.rgb->path = "/dev/video4";  // routed to the left fake, which answers only at its own path
  sys.left.formats = {V4L2_PIX_FMT_YUYV};
  auto r = HardwareRig::open(d, "rig.yaml", HardwareRigNeeds{}, sys, lines, kms);
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().message().find("rig.yaml: devices/ir_left: /dev/video0 (fake sensor): format GREY not offered"),
            std::string_view::npos)
      << r.status().message();
  sys.left.formats = {V4L2_PIX_FMT_GREY};
  d = devices();
  d.strobe.reset();
  r = HardwareRig::open(d, "rig.yaml", HardwareRigNeeds{}, sys, lines, kms);
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().message().find("devices/strobe: missing"), std::string_view::npos) << r.status().message();
}

TEST(HardwareRig, SteadyStateLoopOverTheDriversMakesNoHeapAllocation) {
  RigSys sys;
  FakeLines lines;
  FakeKms kms;
  auto r = HardwareRig::open(devices(), "rig.yaml", HardwareRigNeeds{}, sys, lines, kms);
  ASSERT_TRUE(r.is_ok()) << r.status().message();
  SumStage tracker;
  FillStage projection;
  pipeline::ApplianceConfig config;
  config.realtime = false;  // tests run unprivileged
  config.frame_rate_hz = 240;
  config.strobe = hal::StrobePulse{200'000, 0};
  config.allocation_window_start = 50;
  config.allocation_window_frames = 500;
  pipeline::Appliance app((*r)->rig(), tracker, projection, config);
  std::atomic<bool> stop{false};
  ASSERT_TRUE(app.run(stop, 560).is_ok());
  EXPECT_EQ(app.stats().frames_presented, 560u);
  EXPECT_GT(app.stats().pairs_captured, 100u);
  // Every captured pair armed the strobe: trigger and strobe up and down.
  EXPECT_GE(lines.edges, 4 * app.stats().pairs_captured);
  EXPECT_GE(kms.flips, 560u);
  EXPECT_EQ(app.stats().steady_state_allocations, 0);
}

}  // namespace
}  // namespace fabmark::cli
