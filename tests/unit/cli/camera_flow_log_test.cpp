// SPDX-License-Identifier: MIT
#include "app/cli/camera_flow_log.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace fabmark::cli {
namespace {

constexpr MonoNs kSecond = 1'000'000'000;

// Everything written to a tmpfile, read back.
std::string contents(std::FILE* f) {
  std::string text;
  std::rewind(f);
  char buf[512];
  while (std::fgets(buf, sizeof buf, f) != nullptr) text += buf;
  std::fseek(f, 0, SEEK_END);
  return text;
}

CameraFlowSample at(double s, std::uint64_t pairs) {
  CameraFlowSample x;
  x.now_ns = static_cast<MonoNs>(s * 1e9);
  x.pairs = pairs;
  return x;
}

pipeline::CameraFault fault(const char* camera, const char* message, double at_s) {
  pipeline::CameraFault f;
  std::snprintf(f.camera, sizeof f.camera, "%s", camera);
  std::snprintf(f.message, sizeof f.message, "%s", message);
  f.at_ns = static_cast<MonoNs>(at_s * 1e9);
  return f;
}

// A log from time 0 into a temporary file.
class CameraFlowLogTest : public ::testing::Test {
 protected:
  ~CameraFlowLogTest() override {
    if (out != nullptr) std::fclose(out);
  }
  std::FILE* out = std::tmpfile();
  CameraFlowLog log{at(0, 0), out};
};

// The sample at `s` seconds with `pairs` so far and fault `version` (from `camera`,
// at `fault_s`) the newest.
CameraFlowSample with_fault(double s, std::uint64_t pairs, std::uint64_t version, const char* camera,
                            const char* message, double fault_s) {
  CameraFlowSample x = at(s, pairs);
  x.ir.version = version;
  x.ir.fault = fault(camera, message, fault_s);
  return x;
}

TEST_F(CameraFlowLogTest, ALossIsToldOnceWithItsCauseAndTheReturnWithItsLength) {
  ASSERT_NE(out, nullptr);
  EXPECT_TRUE(log.update(at(1, 60)));
  EXPECT_TRUE(log.update(at(2, 120)));
  EXPECT_EQ(contents(out), "");  // pairs flowing: nothing to say

  // Pairs came in during this ping, before the loss.
  EXPECT_TRUE(log.update(with_fault(3, 150, 1, "IR-left", "/dev/video0: VIDIOC_DQBUF: Input/output error", 2.5)));
  EXPECT_EQ(contents(out), "fabmarkd: IR-left lost: /dev/video0: VIDIOC_DQBUF: Input/output error\n");

  // Reopens that fail publish faults of their own: not repeated.
  CameraFlowSample stalled = with_fault(4, 150, 5, "IR-left", "/dev/video0: lost (3 reopen attempts)", 3.8);
  EXPECT_FALSE(log.update(stalled));
  // A pair from before the newest loss is not a return.
  stalled.now_ns = 5 * kSecond;
  stalled.ir.back_ns = 3 * kSecond;
  EXPECT_FALSE(log.update(stalled));

  CameraFlowSample back = at(6, 200);
  back.recoveries = 4;
  back.ir = stalled.ir;
  back.ir.back_ns = static_cast<MonoNs>(5.75 * 1e9);
  EXPECT_TRUE(log.update(back));
  // Measured from the first loss (2.5 s) to the first pair after the last (5.75 s).
  EXPECT_EQ(contents(out),
            "fabmarkd: IR-left lost: /dev/video0: VIDIOC_DQBUF: Input/output error\n"
            "fabmarkd: IR pairs again 3.25 s after the loss; 4 camera restarts so far\n");
  back.now_ns = 7 * kSecond;
  back.pairs = 260;
  EXPECT_TRUE(log.update(back));
  EXPECT_EQ(contents(out).size(), 143u);  // the two lines above, nothing more
}

TEST_F(CameraFlowLogTest, ALossAndItsReturnWithinOnePingAreBothTold) {
  ASSERT_NE(out, nullptr);
  CameraFlowSample s = with_fault(1, 40, 1, "IR-right", "/dev/video2: gone", 0.4);
  s.ir.back_ns = static_cast<MonoNs>(0.5 * 1e9);
  s.recoveries = 1;
  EXPECT_TRUE(log.update(s));
  EXPECT_EQ(contents(out),
            "fabmarkd: IR-right lost: /dev/video2: gone\n"
            "fabmarkd: IR pairs again 0.10 s after the loss; 1 camera restarts so far\n");
}

TEST_F(CameraFlowLogTest, PairsThatStopWithoutALostCameraAreTimeouts) {
  ASSERT_NE(out, nullptr);
  EXPECT_TRUE(log.update(at(1, 60)));
  EXPECT_FALSE(log.update(at(2.5, 60)));
  EXPECT_FALSE(log.update(at(3.5, 60)));  // told once
  EXPECT_TRUE(log.update(at(4.5, 90)));
  EXPECT_EQ(contents(out),
            "fabmarkd: no IR pairs for 1.5 s; no camera reported lost, the frames time out\n"
            "fabmarkd: IR pairs again after 3.5 s\n");
}

TEST_F(CameraFlowLogTest, TheRgbCamerasLossAndReturnAreToldBesideFlowingPairs) {
  ASSERT_NE(out, nullptr);
  CameraFlowSample s = at(1, 60);
  s.rgb.version = 1;
  s.rgb.fault = fault("RGB", "/dev/video4: VIDIOC_DQBUF: No such device", 0.6);
  EXPECT_TRUE(log.update(s));  // the IR pairs flow on
  s.now_ns = 2 * kSecond;
  s.pairs = 120;
  s.rgb.version = 3;  // failed reopens: not repeated
  s.rgb.fault.at_ns = static_cast<MonoNs>(1.7 * 1e9);
  EXPECT_TRUE(log.update(s));
  s.now_ns = 3 * kSecond;
  s.pairs = 180;
  s.rgb.back_ns = static_cast<MonoNs>(2.35 * 1e9);
  EXPECT_TRUE(log.update(s));
  // From the first loss (0.6 s) to the first frame after the newest (2.35 s).
  const std::string told =
      "fabmarkd: RGB lost: /dev/video4: VIDIOC_DQBUF: No such device; the compensation keeps what it learnt "
      "until the camera is back\n"
      "fabmarkd: RGB frames again 1.75 s after the loss\n";
  EXPECT_EQ(contents(out), told);
  s.now_ns = 4 * kSecond;
  s.pairs = 240;
  EXPECT_TRUE(log.update(s));
  EXPECT_EQ(contents(out), told);  // nothing more
}

}  // namespace
}  // namespace fabmark::cli
