// SPDX-License-Identifier: MIT
// DrmProjector against a mocked KMS card: pipe selection, atomic vs legacy,
// double/triple buffering, EBUSY flips, vblank accounting, CRTC restore; and the
// DRM event parser of LibdrmDevice on crafted bytes.
#include "drivers/drm/drm_projector.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mman.h>

#include <cstring>
#include <vector>

#include "drivers/drm/drm_select.hpp"

namespace fabmark::drivers::drm {
namespace {

using ::testing::_;
using ::testing::HasSubstr;
using ::testing::Invoke;
using ::testing::IsNull;
using ::testing::NiceMock;
using ::testing::NotNull;
using ::testing::Pointee;
using ::testing::Return;

drmModeModeInfo make_mode(int w, int h, int hz, bool preferred = false) {
  drmModeModeInfo m{};
  m.hdisplay = static_cast<std::uint16_t>(w);
  m.vdisplay = static_cast<std::uint16_t>(h);
  m.htotal = static_cast<std::uint16_t>(w + 100);
  m.vtotal = static_cast<std::uint16_t>(h + 20);
  m.clock = static_cast<std::uint32_t>(static_cast<long>(m.htotal) * m.vtotal * hz / 1000);
  m.vrefresh = static_cast<std::uint32_t>(hz);
  m.type = preferred ? DRM_MODE_TYPE_PREFERRED : 0;
  std::snprintf(m.name, sizeof m.name, "%dx%d", w, h);
  return m;
}

MATCHER_P2(ModeIs, w, h, "") { return arg != nullptr && arg->hdisplay == w && arg->vdisplay == h; }

// Memory for dumb buffers, a poll that is always readable and a fake clock.
class CardSys : public Sys {
 public:
  int open(const char*, int) override { return 5; }
  int close(int fd) override {
    closed.push_back(fd);
    return 0;
  }
  int ioctl(int, unsigned long, void*) override { return 0; }
  int poll(pollfd* fds, nfds_t, int timeout_ms) override {
    if (!readable) {
      clock += static_cast<MonoNs>(timeout_ms) * 1'000'000;
      return 0;
    }
    fds[0].revents = POLLIN;
    return 1;
  }
  ssize_t read(int, void* buffer, std::size_t size) override {
    const std::size_t n = std::min(size, events.size());
    std::memcpy(buffer, events.data(), n);
    return static_cast<ssize_t>(n);
  }
  void* mmap(std::size_t length, int, int, int, off_t) override {
    memory.emplace_back(length);
    return memory.back().data();
  }
  int munmap(void*, std::size_t) override {
    ++unmapped;
    return 0;
  }
  MonoNs now_ns() override { return clock; }
  void sleep_until_ns(MonoNs t) override { clock = std::max(clock, t); }

  bool readable = true;
  MonoNs clock = 5'000'000'000;
  int unmapped = 0;
  std::vector<std::vector<std::byte>> memory;
  std::vector<char> events;
  std::vector<int> closed;
};

class MockKms : public KmsDevice {
 public:
  MOCK_METHOD(Status, open, (const char* path), (override));
  MOCK_METHOD(void, close, (), (noexcept, override));
  MOCK_METHOD(int, fd, (), (const, override));
  MOCK_METHOD(const char*, path, (), (const, override));
  MOCK_METHOD(Result<std::uint64_t>, get_cap, (std::uint64_t cap), (override));
  MOCK_METHOD(Result<KmsResources>, resources, (), (override));
  MOCK_METHOD(Result<KmsConnector>, connector, (std::uint32_t id), (override));
  MOCK_METHOD(Result<KmsEncoder>, encoder, (std::uint32_t id), (override));
  MOCK_METHOD(Result<KmsCrtc>, crtc, (std::uint32_t id), (override));
  MOCK_METHOD(Result<DumbBuffer>, create_dumb, (std::uint32_t w, std::uint32_t h), (override));
  MOCK_METHOD(Result<std::uint64_t>, map_dumb, (std::uint32_t handle), (override));
  MOCK_METHOD(void, destroy_dumb, (std::uint32_t handle), (noexcept, override));
  MOCK_METHOD(Result<std::uint32_t>, add_fb,
              (std::uint32_t w, std::uint32_t h, std::uint32_t pitch, std::uint32_t handle), (override));
  MOCK_METHOD(void, remove_fb, (std::uint32_t fb), (noexcept, override));
  MOCK_METHOD(Status, set_crtc,
              (std::uint32_t crtc, std::uint32_t fb, std::uint32_t x, std::uint32_t y, const std::uint32_t* conns,
               int count, const drmModeModeInfo* mode),
              (override));
  MOCK_METHOD(Status, page_flip, (std::uint32_t crtc, std::uint32_t fb, std::uint64_t user_data), (override));
  MOCK_METHOD(Status, enable_atomic, (), (override));
  MOCK_METHOD(Result<AtomicPipe>, atomic_pipe, (std::uint32_t crtc, std::uint32_t connector), (override));
  MOCK_METHOD(Status, atomic_commit,
              (const AtomicPipe& pipe, std::uint32_t fb, const drmModeModeInfo* mode, std::uint64_t user_data),
              (override));
  MOCK_METHOD(Status, attach_writeback, (AtomicPipe & pipe), (override));
  MOCK_METHOD(Status, atomic_flip_writeback,
              (const AtomicPipe& pipe, std::uint32_t fb, std::uint64_t user_data, std::uint32_t writeback_fb,
               std::int32_t* out_fence),
              (override));
  MOCK_METHOD(Result<int>, read_flips, (FlipEvent * out, int capacity), (override));
};

// One Virtual-1 connector (1024x768 preferred) on encoder 30, CRTC 40 showing fb 7.
class DrmProjectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ON_CALL(kms, path()).WillByDefault(Return("/dev/dri/card0"));
    ON_CALL(kms, fd()).WillByDefault(Invoke([this] { return open_ ? 5 : -1; }));
    ON_CALL(kms, open(_)).WillByDefault(Invoke([this](const char*) {
      open_ = true;
      return Status::ok();
    }));
    ON_CALL(kms, close()).WillByDefault(Invoke([this] { open_ = false; }));
    ON_CALL(kms, get_cap(_)).WillByDefault(Return(Result<std::uint64_t>(1)));
    ON_CALL(kms, resources()).WillByDefault(Return(Result<KmsResources>(KmsResources{{31}, {30}, {40, 41}})));
    connector.id = 31;
    connector.type = DRM_MODE_CONNECTOR_VIRTUAL;
    connector.type_id = 1;
    connector.connected = true;
    connector.encoder_id = 30;
    connector.encoders = {30};
    connector.modes = {make_mode(1920, 1080, 60), make_mode(1024, 768, 60, true), make_mode(640, 480, 75)};
    ON_CALL(kms, connector(31)).WillByDefault(Invoke([this](std::uint32_t) {
      return Result<KmsConnector>(connector);
    }));
    ON_CALL(kms, encoder(30)).WillByDefault(Return(Result<KmsEncoder>(KmsEncoder{30, 40, 0x3})));
    saved.id = 40;
    saved.fb_id = 7;
    saved.mode_valid = true;
    saved.mode = make_mode(640, 480, 75);
    ON_CALL(kms, crtc(40)).WillByDefault(Invoke([this](std::uint32_t) { return Result<KmsCrtc>(saved); }));
    ON_CALL(kms, create_dumb(_, _)).WillByDefault(Invoke([this](std::uint32_t w, std::uint32_t h) {
      ++handles_;
      return Result<DumbBuffer>(DumbBuffer{handles_, w * 4, static_cast<std::uint64_t>(w) * 4 * h});
    }));
    ON_CALL(kms, map_dumb(_)).WillByDefault(Return(Result<std::uint64_t>(0x10000)));
    ON_CALL(kms, add_fb(_, _, _, _))
        .WillByDefault(Invoke([](std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t handle) {
          return Result<std::uint32_t>(100 + handle);
        }));
    ON_CALL(kms, set_crtc(_, _, _, _, _, _, _)).WillByDefault(Return(Status::ok()));
    ON_CALL(kms, page_flip(_, _, _)).WillByDefault(Return(Status::ok()));
    ON_CALL(kms, enable_atomic())
        .WillByDefault(Return(Status::error(ErrorCode::unsupported, "/dev/dri/card0: drmSetClientCap: not supported")));
    ON_CALL(kms, atomic_commit(_, _, _, _)).WillByDefault(Return(Status::ok()));
    // No event yet; a millisecond passes so waits reach their deadline.
    ON_CALL(kms, read_flips(_, _)).WillByDefault(Invoke([this](FlipEvent*, int) {
      sys.clock += ms_to_ns(1);
      return Result<int>(0);
    }));
  }

  // Makes read_flips report the completion of the flip tagged `user_data`.
  void complete_flip(std::uint64_t user_data, std::uint32_t sequence, MonoNs at) {
    EXPECT_CALL(kms, read_flips(NotNull(), _)).WillOnce(Invoke([=](FlipEvent* out, int) {
      out[0] = FlipEvent{40, sequence, at, user_data};
      return Result<int>(1);
    }));
  }

  CardSys sys;
  NiceMock<MockKms> kms;
  KmsConnector connector;
  KmsCrtc saved;
  DrmConfig config;

 private:
  bool open_ = false;
  std::uint32_t handles_ = 0;
};

TEST_F(DrmProjectorTest, LegacyModesetFlipsOnEventsAndRestoresTheSavedCrtc) {
  EXPECT_CALL(kms, set_crtc(40, 101, 0, 0, Pointee(31u), 1, ModeIs(1024, 768))).WillOnce(Return(Status::ok()));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p) << p.status().c_str();
  DrmProjector& out = **p;
  EXPECT_FALSE(out.atomic());
  EXPECT_EQ(out.mode().width, 1024);
  EXPECT_NEAR(out.mode().refresh_hz, 60.0, 0.1);
  EXPECT_EQ(out.front(), 0);

  auto back = out.acquire();
  ASSERT_TRUE(back);
  EXPECT_EQ(back->index, 1);
  EXPECT_EQ(back->stride, 4096);
  EXPECT_EQ(back->pixels.size(), 4096u * 768u);
  EXPECT_CALL(kms, page_flip(40, 102, 2)).WillOnce(Return(Status::ok()));
  ASSERT_TRUE(out.present(*back));
  // Double buffering: one on screen, one queued, nothing left to draw into.
  EXPECT_EQ(out.acquire().status().code(), ErrorCode::busy);
  EXPECT_EQ(out.present(*back).code(), ErrorCode::busy);

  complete_flip(2, 1000, 6'000'000'000);
  ASSERT_TRUE(out.wait_vblank(sys.clock + ms_to_ns(50)));
  EXPECT_EQ(out.front(), 1);
  EXPECT_EQ(out.last_vblank_ns(), 6'000'000'000);
  EXPECT_EQ(out.stats().flips, 1u);
  auto again = out.acquire();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->index, 0);

  ::testing::Mock::VerifyAndClearExpectations(&kms);
  EXPECT_CALL(kms, set_crtc(40, 7, 0, 0, Pointee(31u), 1, ModeIs(640, 480))).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, remove_fb(_)).Times(2);
  EXPECT_CALL(kms, destroy_dumb(_)).Times(2);
  p->reset();
  EXPECT_EQ(sys.unmapped, 2);
}

TEST_F(DrmProjectorTest, AtomicCommitsWhenTheDriverHasThem) {
  AtomicPipe pipe;
  pipe.plane = 50;
  pipe.crtc = 40;
  EXPECT_CALL(kms, enable_atomic()).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, atomic_pipe(40, 31)).WillOnce(Return(Result<AtomicPipe>(pipe)));
  EXPECT_CALL(kms, atomic_commit(_, 101, ModeIs(1024, 768), 0)).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, set_crtc(_, _, _, _, _, _, _)).Times(0);
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p) << p.status().c_str();
  EXPECT_TRUE((*p)->atomic());
  auto back = (*p)->acquire();
  ASSERT_TRUE(back);
  EXPECT_CALL(kms, atomic_commit(_, 102, IsNull(), 2)).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, page_flip(_, _, _)).Times(0);
  ASSERT_TRUE((*p)->present(*back));
  complete_flip(2, 1, 7'000'000'000);
  ASSERT_TRUE((*p)->wait_vblank(sys.clock + ms_to_ns(50)));
  ::testing::Mock::VerifyAndClearExpectations(&kms);
}

MATCHER_P(WritesBackThrough, connector, "") { return arg.writeback == connector; }

// Atomic KMS (plane 50 on CRTC 40) and a projector asked for scan-out copies.
void expect_atomic_with_writeback(NiceMock<MockKms>& kms, DrmConfig& config) {
  config.writeback = true;
  AtomicPipe pipe;
  pipe.plane = 50;
  pipe.crtc = 40;
  EXPECT_CALL(kms, enable_atomic()).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, atomic_pipe(40, 31)).WillOnce(Return(Result<AtomicPipe>(pipe)));
}

TEST_F(DrmProjectorTest, ScanoutCopyRidesOnTheNextFlipAndIsShownOnceTheFenceSignals) {
  expect_atomic_with_writeback(kms, config);
  EXPECT_CALL(kms, attach_writeback(_)).WillOnce(Invoke([](AtomicPipe& p) {
    p.writeback = 77;
    return Status::ok();
  }));
  // The modeset routes the writeback connector (the pipe carries it) and shows buffer 0.
  EXPECT_CALL(kms, atomic_commit(WritesBackThrough(77u), 101, ModeIs(1024, 768), 0)).WillOnce(Return(Status::ok()));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p) << p.status().c_str();
  DrmProjector& out = **p;
  ASSERT_TRUE(out.can_copy_scanout());
  // Buffers 0 and 1 are handles 1 and 2 (fb 101, 102); the copy is handle 3 (fb 103).
  ASSERT_EQ(sys.memory.size(), 3u);

  // Without a request a flip is a plain one.
  auto back = out.acquire();
  ASSERT_TRUE(back);
  EXPECT_CALL(kms, atomic_commit(_, 102, IsNull(), 2)).WillOnce(Return(Status::ok()));
  ASSERT_TRUE(out.present(*back));
  complete_flip(2, 1, 7'000'000'000);
  ASSERT_TRUE(out.wait_vblank(sys.clock + ms_to_ns(50)));

  ASSERT_TRUE(out.request_scanout_copy());
  EXPECT_FALSE(out.request_scanout_copy());  // one at a time
  back = out.acquire();
  ASSERT_TRUE(back);
  EXPECT_CALL(kms, atomic_flip_writeback(_, 101, 1, 103, NotNull()))
      .WillOnce(Invoke([](const AtomicPipe&, std::uint32_t, std::uint64_t, std::uint32_t, std::int32_t* fence) {
        *fence = 9;  // the sync_file the kernel hands back
        return Status::ok();
      }));
  ASSERT_TRUE(out.present(*back));
  sys.memory[2][4096 * 10 + 4 * 20] = std::byte{0x5a};  // what the writeback wrote
  auto copy = out.wait_scanout_copy(100);
  ASSERT_TRUE(copy) << copy.status().c_str();
  EXPECT_EQ(copy->width, 1024);
  EXPECT_EQ(copy->height, 768);
  EXPECT_EQ(copy->stride, 4096);
  EXPECT_EQ(copy->pixels[4096 * 10 + 4 * 20], std::byte{0x5a});
  EXPECT_FALSE(out.request_scanout_copy());  // held until released
  out.release_scanout_copy();
  EXPECT_THAT(sys.closed, ::testing::Contains(9));
  EXPECT_TRUE(out.request_scanout_copy());
  ::testing::Mock::VerifyAndClearExpectations(&kms);
}

TEST_F(DrmProjectorTest, ARefusedWritebackStillShowsTheFrameAndSaysWhy) {
  expect_atomic_with_writeback(kms, config);
  EXPECT_CALL(kms, attach_writeback(_)).WillOnce(Invoke([](AtomicPipe& p) {
    p.writeback = 77;
    return Status::ok();
  }));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p) << p.status().c_str();
  ASSERT_TRUE((*p)->request_scanout_copy());
  auto back = (*p)->acquire();
  ASSERT_TRUE(back);
  EXPECT_CALL(kms, atomic_flip_writeback(_, 102, 2, 103, NotNull()))
      .WillOnce(Return(Status::error(ErrorCode::invalid_argument, "DRM_IOCTL_MODE_ATOMIC: Invalid argument")));
  EXPECT_CALL(kms, atomic_commit(_, 102, IsNull(), 2)).WillOnce(Return(Status::ok()));
  ASSERT_TRUE((*p)->present(*back));
  auto copy = (*p)->wait_scanout_copy(100);
  ASSERT_FALSE(copy);
  EXPECT_THAT(copy.status().c_str(), HasSubstr("scan-out copy: DRM_IOCTL_MODE_ATOMIC: Invalid argument"));
  (*p)->release_scanout_copy();
  EXPECT_TRUE((*p)->request_scanout_copy());
}

TEST_F(DrmProjectorTest, ScanoutCopyOnACardWithoutWritebackIsRefusedAtOpen) {
  expect_atomic_with_writeback(kms, config);
  EXPECT_CALL(kms, attach_writeback(_))
      .WillOnce(
          Return(Status::error(ErrorCode::unsupported, "/dev/dri/card0: no writeback connector can take CRTC 40")));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_THAT(p.status().c_str(), HasSubstr("scan-out copy: /dev/dri/card0: no writeback connector can take CRTC 40"));

  config.allow_atomic = false;  // legacy KMS has no writeback at all
  auto legacy = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(legacy);
  EXPECT_THAT(legacy.status().c_str(), HasSubstr("needs atomic KMS"));
}

TEST_F(DrmProjectorTest, AtomicWithoutAPrimaryPlaneFallsBackToLegacy) {
  EXPECT_CALL(kms, enable_atomic()).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, atomic_pipe(_, _))
      .WillOnce(Return(Result<AtomicPipe>(Status::error(ErrorCode::unsupported, "no primary plane"))));
  EXPECT_CALL(kms, set_crtc(40, 101, _, _, _, _, NotNull())).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, set_crtc(40, 7, _, _, _, _, NotNull())).WillOnce(Return(Status::ok()));  // the restore
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p);
  EXPECT_FALSE((*p)->atomic());
}

TEST_F(DrmProjectorTest, ForcedLegacyNeverAsksForAtomic) {
  config.allow_atomic = false;
  EXPECT_CALL(kms, enable_atomic()).Times(0);
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p);
}

TEST_F(DrmProjectorTest, PageFlipEbusyIsBusyAndNothingIsPending) {
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p);
  auto back = (*p)->acquire();
  ASSERT_TRUE(back);
  EXPECT_CALL(kms, page_flip(_, _, _)).WillOnce(Return(sys_error("/dev/dri/card0", "drmModePageFlip", EBUSY)));
  const Status s = (*p)->present(*back);
  EXPECT_EQ(s.code(), ErrorCode::busy);
  EXPECT_THAT(s.c_str(), HasSubstr("/dev/dri/card0: drmModePageFlip: Device or resource busy"));
  EXPECT_TRUE((*p)->wait_vblank(sys.clock + ms_to_ns(10)));  // nothing queued: returns at once
  EXPECT_CALL(kms, page_flip(_, _, _)).WillOnce(Return(Status::ok()));
  EXPECT_TRUE((*p)->present(*back));  // the retry after the vblank goes through
}

TEST_F(DrmProjectorTest, TripleBufferingDrawsWhileAFlipIsPending) {
  config.buffers = 3;
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p);
  auto a = (*p)->acquire();
  ASSERT_TRUE(a);
  ASSERT_TRUE((*p)->present(*a));
  auto b = (*p)->acquire();
  ASSERT_TRUE(b) << b.status().c_str();
  EXPECT_NE(b->index, a->index);
  EXPECT_NE(b->index, (*p)->front());
}

TEST_F(DrmProjectorTest, SkippedVblanksAreCountedAsMissed) {
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p);
  for (std::uint32_t seq : {10u, 11u, 14u}) {
    auto back = (*p)->acquire();
    ASSERT_TRUE(back);
    ASSERT_TRUE((*p)->present(*back));
    complete_flip(static_cast<std::uint64_t>(back->index) + 1, seq, sys.clock);
    ASSERT_TRUE((*p)->wait_vblank(sys.clock + ms_to_ns(50)));
  }
  EXPECT_EQ((*p)->stats().flips, 3u);
  EXPECT_EQ((*p)->stats().missed_vblanks, 2u);
}

TEST_F(DrmProjectorTest, FlipThatNeverCompletesTimesOut) {
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p);
  auto back = (*p)->acquire();
  ASSERT_TRUE(back && (*p)->present(*back));
  sys.readable = false;
  const Status s = (*p)->wait_vblank(sys.clock + ms_to_ns(30));
  EXPECT_EQ(s.code(), ErrorCode::timeout);
  EXPECT_THAT(s.c_str(), HasSubstr("CRTC 40"));
}

TEST_F(DrmProjectorTest, ConfiguredConnectorAndMode) {
  config.connector = "Virtual-1";
  config.width = 640;
  config.height = 480;
  config.refresh_hz = 75;
  EXPECT_CALL(kms, set_crtc(40, 101, _, _, _, 1, ModeIs(640, 480))).WillOnce(Return(Status::ok()));
  EXPECT_CALL(kms, set_crtc(40, 7, _, _, _, 1, ModeIs(640, 480))).WillOnce(Return(Status::ok()));  // the restore
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p) << p.status().c_str();
  EXPECT_NEAR((*p)->mode().refresh_hz, 75.0, 0.1);
}

TEST_F(DrmProjectorTest, UnknownConnectorListsWhatTheCardHas) {
  config.connector = "HDMI-A-1";
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.status().code(), ErrorCode::not_found);
  EXPECT_STREQ(p.status().c_str(), "/dev/dri/card0: no connector named HDMI-A-1 (card has: Virtual-1)");
}

TEST_F(DrmProjectorTest, UnknownModeListsTheOffers) {
  config.width = 800;
  config.height = 600;
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_THAT(p.status().c_str(), HasSubstr("offers 1920x1080@60 1024x768@60 640x480@75"));
}

TEST_F(DrmProjectorTest, DisconnectedConnectorIsSkipped) {
  connector.connected = false;
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_THAT(p.status().c_str(), HasSubstr("Virtual-1 (disconnected)"));
}

TEST_F(DrmProjectorTest, CrtcFromPossibleCrtcsWhenNoEncoderIsBound) {
  connector.encoder_id = 0;
  ON_CALL(kms, encoder(30)).WillByDefault(Return(Result<KmsEncoder>(KmsEncoder{30, 0, 0x2})));
  ON_CALL(kms, crtc(41)).WillByDefault(Return(Result<KmsCrtc>(KmsCrtc{41, 0, 0, 0, false, {}})));
  EXPECT_CALL(kms, set_crtc(41, 101, _, _, _, _, NotNull())).WillOnce(Return(Status::ok()));
  // Nothing was on CRTC 41 before: switched off on exit, not left lit.
  EXPECT_CALL(kms, set_crtc(41, 0, 0, 0, IsNull(), 0, IsNull())).WillOnce(Return(Status::ok()));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_TRUE(p) << p.status().c_str();
  EXPECT_EQ((*p)->crtc_id(), 41u);
}

TEST_F(DrmProjectorTest, CardWithoutDumbBuffersIsUnsupported) {
  ON_CALL(kms, get_cap(DRM_CAP_DUMB_BUFFER)).WillByDefault(Return(Result<std::uint64_t>(0)));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.status().code(), ErrorCode::unsupported);
}

TEST_F(DrmProjectorTest, WallClockVblankStampsAreRefused) {
  ON_CALL(kms, get_cap(DRM_CAP_TIMESTAMP_MONOTONIC)).WillByDefault(Return(Result<std::uint64_t>(0)));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_THAT(p.status().c_str(), HasSubstr("DRM_CAP_TIMESTAMP_MONOTONIC"));
}

TEST_F(DrmProjectorTest, ModesetFailureCarriesTheCall) {
  ON_CALL(kms, set_crtc(_, _, _, _, _, _, _))
      .WillByDefault(Return(sys_error("/dev/dri/card0", "drmModeSetCrtc", EACCES)));
  auto p = DrmProjector::open(sys, kms, config);
  ASSERT_FALSE(p);
  EXPECT_STREQ(p.status().c_str(), "/dev/dri/card0: drmModeSetCrtc: Permission denied");
}

TEST(LibdrmDevice, ParsesFlipEventsAndSkipsOthers) {
  CardSys sys;
  drm_event_vblank flip{};
  flip.base.type = DRM_EVENT_FLIP_COMPLETE;
  flip.base.length = sizeof flip;
  flip.user_data = 3;
  flip.tv_sec = 12;
  flip.tv_usec = 345;
  flip.sequence = 99;
  flip.crtc_id = 40;
  drm_event_vblank vblank = flip;
  vblank.base.type = DRM_EVENT_VBLANK;
  sys.events.resize(2 * sizeof flip);
  std::memcpy(sys.events.data(), &vblank, sizeof vblank);
  std::memcpy(sys.events.data() + sizeof vblank, &flip, sizeof flip);
  LibdrmDevice dev(sys);
  ASSERT_TRUE(dev.open("/dev/dri/card0"));
  FlipEvent out[4];
  auto n = dev.read_flips(out, 4);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 1);
  EXPECT_EQ(out[0].user_data, 3u);
  EXPECT_EQ(out[0].sequence, 99u);
  EXPECT_EQ(out[0].crtc_id, 40u);
  EXPECT_EQ(out[0].vblank_ns, 12'000'345'000);
}

TEST(DrmSelect, RefreshFromPixelClock) {
  EXPECT_NEAR(refresh_hz(make_mode(1024, 768, 60)), 60.0, 0.1);
  KmsConnector c;
  c.type = DRM_MODE_CONNECTOR_HDMIA;
  c.type_id = 2;
  EXPECT_EQ(connector_name(c), "HDMI-A-2");
}

}  // namespace
}  // namespace fabmark::drivers::drm
