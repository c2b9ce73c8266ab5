// SPDX-License-Identifier: MIT
// A V4L2 capture device in memory, speaking the ioctls V4l2Camera uses, with a
// fake clock: frames "arrive" when poll() lets time pass. Faults: a device that
// is unplugged (every call ENODEV, open ENOENT), a call that fails once with a
// chosen errno, sequence gaps. MockSys wraps it so tests can EXPECT_CALL on any
// system call while the fake answers by default.
#pragma once

#include <gmock/gmock.h>
#include <linux/videodev2.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "drivers/sys/sys.hpp"

namespace fabmark::drivers::test {

class FakeV4l2 : public Sys {
 public:
  FakeV4l2();

  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override;
  ssize_t read(int fd, void* buffer, std::size_t size) override;
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* address, std::size_t length) override;
  MonoNs now_ns() override { return clock_ns; }
  void sleep_until_ns(MonoNs when_ns) override;

  // Device model.
  std::string path = "/dev/video0";
  std::string card = "fake sensor";
  std::uint32_t caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y10, V4L2_PIX_FMT_Y16, V4L2_PIX_FMT_YUYV};
  int max_width = 4096;  // larger requests are clamped, as drivers do
  int max_buffers = 8;
  bool has_timeperframe = true;
  std::map<std::uint32_t, v4l2_queryctrl> controls;
  std::map<std::uint32_t, std::int32_t> control_values;
  MonoNs frame_interval_ns = 16'666'667;
  bool stalled = false;  // poll never sees a frame
  std::uint32_t buffer_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;

  // State the tests look at.
  bool present = true;
  bool streaming = false;
  int open_fds = 0;
  int opens = 0;
  int mapped = 0;
  std::uint32_t width = 0, height = 0, pixelformat = 0;
  v4l2_fract timeperframe{1, 60};
  std::uint32_t sequence = 0;
  MonoNs clock_ns = 1'000'000'000;
  std::vector<MonoNs> sleeps;  // every sleep_until target
  std::vector<std::uint32_t> queued;
  int ready = 0;  // frames captured into queued buffers, waiting for DQBUF

  // Faults.
  void unplug() { present = false; }
  void replug() {
    present = true;
    fd_generation_ = ++generation_;
  }
  void fail_once(unsigned long request, int err) { fail_[request] = err; }
  void skip_frames(std::uint32_t n) { sequence += n; }
  // vivid's "Inject Fatal Streaming Error" (vb2_queue_error): DQBUF fails with EIO
  // until STREAMOFF or the last close.
  bool stream_broken = false;

 private:
  int buffer_count_ = 0;
  std::uint32_t sizeimage_ = 0;
  std::vector<std::vector<std::byte>> memory_;
  std::map<unsigned long, int> fail_;
  int generation_ = 0;
  int fd_generation_ = 0;
  std::map<int, int> fd_gen_;  // which device generation an fd belongs to
  int next_fd_ = 3;
  void capture_one();
};

class MockSys : public Sys {
 public:
  explicit MockSys(Sys& fake);
  MOCK_METHOD(int, open, (const char* path, int flags), (override));
  MOCK_METHOD(int, close, (int fd), (override));
  MOCK_METHOD(int, ioctl, (int fd, unsigned long request, void* arg), (override));
  MOCK_METHOD(int, poll, (pollfd * fds, nfds_t count, int timeout_ms), (override));
  MOCK_METHOD(ssize_t, read, (int fd, void* buffer, std::size_t size), (override));
  MOCK_METHOD(void*, mmap, (std::size_t length, int prot, int flags, int fd, off_t offset), (override));
  MOCK_METHOD(int, munmap, (void* address, std::size_t length), (override));
  MOCK_METHOD(MonoNs, now_ns, (), (override));
  MOCK_METHOD(void, sleep_until_ns, (MonoNs when_ns), (override));
};

}  // namespace fabmark::drivers::test
