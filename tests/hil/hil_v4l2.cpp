// SPDX-License-Identifier: MIT
// Bench test of drivers/v4l2 on vivid (n_devs=2 node_types=0x101,0x101: two
// capture + output pairs): every HAL format negotiates, streaming delivers
// consecutive sequence numbers with monotonic stamps at the set interval, and
// known frames written to the output node come back through vivid's "Loop Video"
// on the capture node's HDMI input.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>

#include "drivers/v4l2/v4l2_camera.hpp"
#include "drivers/v4l2/v4l2_controls.hpp"
#include "tests/hil/hil_check.hpp"

namespace {

using fabmark::MonoNs;
using fabmark::ms_to_ns;
using fabmark::drivers::RealSys;
using fabmark::drivers::v4l2::V4l2Camera;
using fabmark::drivers::v4l2::V4l2Config;
namespace hal = fabmark::hal;

constexpr const char* kCapture = "/dev/video0";
constexpr const char* kOutput = "/dev/video1";

// vivid's default input list (input_types 0xe4) and output list (0x02).
constexpr int kWebcamInput = 0;
constexpr int kHdmiInput = 3;
constexpr int kHdmiOutput = 1;

std::uint8_t pattern(int x, int y) { return static_cast<std::uint8_t>((x + 2 * y) & 0xff); }

void formats(fabmark::hil::Checks& c, RealSys& sys) {
  for (auto f : {hal::PixelFormat::grey, hal::PixelFormat::y10, hal::PixelFormat::y16, hal::PixelFormat::yuyv}) {
    V4l2Config cfg;
    cfg.path = kCapture;
    cfg.input = kWebcamInput;
    cfg.mode = {640, 480, f, 1.0 / 30.0};
    auto cam = V4l2Camera::open(sys, cfg);
    c.expect(bool(cam), "format %d 640x480 on %s: %s", static_cast<int>(f), kCapture,
             cam ? (*cam)->card() : cam.status().c_str());
  }
}

void streaming(fabmark::hil::Checks& c, RealSys& sys) {
  // Opened through a symlink, the way udev's /dev/v4l/by-id names point at nodes
  // (there is no udev in the bench's initramfs, so the test makes its own).
  const char* by_id = "/tmp/usb-fabmark-vivid-video-index0";
  c.expect(symlink(kCapture, by_id) == 0, "stable name %s -> %s", by_id, kCapture);
  V4l2Config cfg;
  cfg.path = by_id;
  cfg.gain = 42;
  cfg.input = kWebcamInput;
  // vivid's webcam offers 640x480 at up to 25 fps (its interval list shrinks with size).
  cfg.mode = {640, 480, hal::PixelFormat::grey, 1.0 / 25.0};
  cfg.buffer_count = 4;
  auto cam = V4l2Camera::open(sys, cfg);
  if (!c.expect(bool(cam), "open for streaming: %s", cam ? "ok" : cam.status().c_str())) return;
  V4l2Camera& v = **cam;
  v4l2_control gain{V4L2_CID_GAIN, 0}, autogain{V4L2_CID_AUTOGAIN, 1};
  ioctl(v.fd(), VIDIOC_G_CTRL, &gain);
  ioctl(v.fd(), VIDIOC_G_CTRL, &autogain);
  c.expect(v.controls().gain && gain.value == 42 && autogain.value == 0, "manual gain %d, auto-gain %d", gain.value,
           autogain.value);
  const double interval_ms = v.mode().frame_interval_s * 1e3;
  c.expect(std::abs(interval_ms - 40.0) < 1e-3, "frame interval set to %.3f ms", interval_ms);
  if (!c.expect(bool(v.start()), "STREAMON")) return;
  constexpr int kFrames = 60;
  std::vector<MonoNs> stamps;
  std::vector<std::uint32_t> seqs;
  bool monotonic = true, increasing = true;
  for (int i = 0; i < kFrames; ++i) {
    auto f = v.wait(sys.now_ns() + ms_to_ns(2000));
    if (!c.expect(bool(f), "frame %d: %s", i, f ? "ok" : f.status().c_str())) return;
    if (!stamps.empty() && f->exposure_start_ns <= stamps.back()) monotonic = false;
    if (!seqs.empty() && f->sequence <= seqs.back()) increasing = false;
    stamps.push_back(f->exposure_start_ns);
    seqs.push_back(f->sequence);
    v.release(*f);
  }
  c.expect(monotonic, "timestamps strictly increasing (CLOCK_MONOTONIC)");
  c.expect(increasing, "sequence numbers strictly increasing");
  const double per_frame_ms =
      fabmark::ns_to_ms(stamps.back() - stamps.front()) / static_cast<double>(seqs.back() - seqs.front());
  double sum = 0, sum2 = 0, worst = 0;
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    const double d = fabmark::ns_to_ms(stamps[i] - stamps[i - 1]) / (seqs[i] - seqs[i - 1]);
    sum += d;
    sum2 += d * d;
    worst = std::max(worst, std::abs(d - interval_ms));
  }
  const double n = static_cast<double>(stamps.size() - 1);
  const double jitter = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  c.note("captured %d frames: %.3f ms per sequence step, jitter %.3f ms, worst %.3f ms, dropped %llu", kFrames,
         per_frame_ms, jitter, worst, static_cast<unsigned long long>(v.stats().dropped));
  c.expect(std::abs(per_frame_ms - interval_ms) < interval_ms * 0.05,
           "stamp spacing per sequence step %.3f ms matches %.3f ms within 5%%", per_frame_ms, interval_ms);
  c.expect(v.stats().dropped == static_cast<std::uint64_t>(seqs.back() - seqs.front()) - (kFrames - 1),
           "drops counted from sequence gaps (%llu)", static_cast<unsigned long long>(v.stats().dropped));
  c.expect(bool(v.stop()), "STREAMOFF");
}

// The output side is test scaffolding, so it speaks raw V4L2 here.
struct OutputNode {
  int fd = -1;
  std::vector<void*> maps;
  std::vector<std::size_t> sizes;
  ~OutputNode() {
    for (std::size_t i = 0; i < maps.size(); ++i) munmap(maps[i], sizes[i]);
    if (fd >= 0) close(fd);
  }
};

bool start_output(fabmark::hil::Checks& c, OutputNode& out, int& width, int& height) {
  out.fd = open(kOutput, O_RDWR | O_NONBLOCK);
  if (!c.expect(out.fd >= 0, "open %s: %s", kOutput, std::strerror(errno))) return false;
  int output = kHdmiOutput;
  if (!c.expect(ioctl(out.fd, VIDIOC_S_OUTPUT, &output) == 0, "VIDIOC_S_OUTPUT HDMI: %s", std::strerror(errno)))
    return false;
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  if (!c.expect(ioctl(out.fd, VIDIOC_G_FMT, &fmt) == 0, "output VIDIOC_G_FMT: %s", std::strerror(errno))) return false;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  if (!c.expect(ioctl(out.fd, VIDIOC_S_FMT, &fmt) == 0 && fmt.fmt.pix.pixelformat == V4L2_PIX_FMT_YUYV,
                "output VIDIOC_S_FMT YUYV %ux%u", fmt.fmt.pix.width, fmt.fmt.pix.height))
    return false;
  width = static_cast<int>(fmt.fmt.pix.width);
  height = static_cast<int>(fmt.fmt.pix.height);
  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  req.memory = V4L2_MEMORY_MMAP;
  if (!c.expect(ioctl(out.fd, VIDIOC_REQBUFS, &req) == 0, "output REQBUFS: %s", std::strerror(errno))) return false;
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (ioctl(out.fd, VIDIOC_QUERYBUF, &b) != 0) return c.expect(false, "output QUERYBUF: %s", std::strerror(errno));
    void* p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, out.fd, b.m.offset);
    if (p == MAP_FAILED) return c.expect(false, "output mmap: %s", std::strerror(errno));
    out.maps.push_back(p);
    out.sizes.push_back(b.length);
    auto* px = static_cast<std::uint8_t*>(p);
    const int stride = static_cast<int>(fmt.fmt.pix.bytesperline);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        px[y * stride + 2 * x] = pattern(x, y);  // Y
        px[y * stride + 2 * x + 1] = 128;        // U or V: no colour
      }
    }
    b.bytesused = fmt.fmt.pix.sizeimage;
    if (ioctl(out.fd, VIDIOC_QBUF, &b) != 0) return c.expect(false, "output QBUF: %s", std::strerror(errno));
  }
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  return c.expect(ioctl(out.fd, VIDIOC_STREAMON, &type) == 0, "output STREAMON: %s", std::strerror(errno));
}

void requeue_output(OutputNode& out) {
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (ioctl(out.fd, VIDIOC_DQBUF, &b) != 0) return;
    ioctl(out.fd, VIDIOC_QBUF, &b);
  }
}

void loopback(fabmark::hil::Checks& c, RealSys& sys) {
  OutputNode out;
  int width = 0, height = 0;
  if (!start_output(c, out, width, height)) return;
  V4l2Config cfg;
  cfg.path = kCapture;
  cfg.input = kHdmiInput;
  cfg.mode = {width, height, hal::PixelFormat::yuyv, 1.0 / 60.0};
  auto cam = V4l2Camera::open(sys, cfg);
  if (!c.expect(bool(cam), "open HDMI input %dx%d YUYV: %s", width, height, cam ? "ok" : cam.status().c_str())) return;
  V4l2Camera& v = **cam;
  for (const char* name : {"Loop Video", "OSD Text Mode"}) {
    auto id = fabmark::drivers::v4l2::find_control(sys, v.fd(), kCapture, name);
    if (!c.expect(bool(id), "control '%s': %s", name, id ? "found" : id.status().c_str())) return;
    // Loop Video on; OSD text "None" (menu item 2) so no counters are drawn over the frame.
    const int value = std::strcmp(name, "Loop Video") == 0 ? 1 : 2;
    const fabmark::Status s = fabmark::drivers::v4l2::set_control(sys, v.fd(), kCapture, *id, value);
    if (!c.expect(bool(s), "set '%s' = %d: %s", name, value, s ? "ok" : s.c_str())) return;
  }
  if (!c.expect(bool(v.start()), "capture STREAMON")) return;
  int matched_frames = 0;
  double best = 0;
  for (int i = 0; i < 30; ++i) {
    requeue_output(out);
    auto f = v.wait(sys.now_ns() + ms_to_ns(2000));
    if (!c.expect(bool(f), "loopback frame %d: %s", i, f ? "ok" : f.status().c_str())) return;
    long same = 0, total = 0;
    for (int y = height / 4; y < 3 * height / 4; y += 3) {
      const auto* line = reinterpret_cast<const std::uint8_t*>(f->line(y));
      for (int x = width / 4; x < 3 * width / 4; x += 3, ++total) same += line[2 * x] == pattern(x, y);
    }
    const double frac = static_cast<double>(same) / static_cast<double>(total);
    best = std::max(best, frac);
    if (frac > 0.99) ++matched_frames;
    v.release(*f);
  }
  c.note("loopback: %d of 30 frames equal the written pattern (best %.1f%% of sampled pixels)", matched_frames,
         100.0 * best);
  c.expect(matched_frames >= 10, "known frames come back through vivid loopback (%d frames)", matched_frames);
}

// A real unplug: vivid's "Disconnect" button marks its nodes unregistered (every
// call on the open descriptor then fails with ENODEV), and vivid registers them
// again when the last user closes, as a USB camera re-enumerates after a replug.
// The camera must notice, close at once, back off, reopen the same path and stream.
void unplug(fabmark::hil::Checks& c, RealSys& sys) {
  V4l2Config cfg;
  cfg.path = kCapture;
  cfg.input = kWebcamInput;
  cfg.mode = {640, 480, hal::PixelFormat::grey, 1.0 / 25.0};
  cfg.reopen_backoff_ns = ms_to_ns(50);
  auto cam = V4l2Camera::open(sys, cfg);
  if (!c.expect(cam && (*cam)->start(), "open and stream before the unplug")) return;
  V4l2Camera& v = **cam;
  auto f = v.wait(sys.now_ns() + ms_to_ns(2000));
  if (!c.expect(bool(f), "frame before the unplug")) return;
  v.release(*f);
  auto id = fabmark::drivers::v4l2::find_control(sys, v.fd(), kCapture, "Disconnect");
  if (!c.expect(bool(id), "vivid 'Disconnect' control: %s", id ? "found" : id.status().c_str())) return;
  c.expect(bool(fabmark::drivers::v4l2::set_control(sys, v.fd(), kCapture, *id, 1)), "pressed 'Disconnect'");
  fabmark::Status lost;
  for (int i = 0; i < 10 && lost.is_ok(); ++i) {
    auto g = v.wait(sys.now_ns() + ms_to_ns(1000));
    if (g)
      v.release(*g);  // frames already captured may still come out
    else
      lost = g.status();
  }
  c.expect(lost.code() == fabmark::ErrorCode::device_lost, "wait() reports the loss: %s", lost.c_str());
  c.expect(v.lost() && v.fd() < 0, "descriptor closed at once");
  const MonoNs lost_at = sys.now_ns();
  auto back = v.wait(sys.now_ns() + ms_to_ns(5000));
  c.expect(bool(back), "frame after the replug: %s", back ? "ok" : back.status().c_str());
  if (back) v.release(*back);
  c.expect(sys.now_ns() - lost_at >= cfg.reopen_backoff_ns, "first reopen waited out the back-off");
  c.note("unplug: %llu reopen attempts, %llu reopen(s)", static_cast<unsigned long long>(v.stats().reopen_attempts),
         static_cast<unsigned long long>(v.stats().reopens));
  c.expect(v.stats().reopens == 1, "reopened once");
}

}  // namespace

int main() {
  fabmark::hil::Checks c("v4l2");
  RealSys sys;
  formats(c, sys);
  streaming(c, sys);
  loopback(c, sys);
  unplug(c, sys);
  return c.finish();
}
