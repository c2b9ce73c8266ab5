// SPDX-License-Identifier: MIT
#include "app/cli/ir_flow_log.hpp"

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

IrFlowSample at(double s, std::uint64_t pairs) {
  IrFlowSample x;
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

TEST(IrFlowLog, ALossIsToldOnceWithItsCauseAndTheReturnWithItsLength) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  IrFlowLog log(at(0, 0), out);
  EXPECT_TRUE(log.update(at(1, 60)));
  EXPECT_TRUE(log.update(at(2, 120)));
  EXPECT_EQ(contents(out), "");  // pairs flowing: nothing to say

  IrFlowSample down = at(3, 150);  // pairs came in during this ping, before the loss
  down.fault_version = 1;
  down.fault = fault("IR-left", "/dev/video0: VIDIOC_DQBUF: Input/output error", 2.5);
  EXPECT_TRUE(log.update(down));
  EXPECT_EQ(contents(out), "fabmarkd: IR-left lost: /dev/video0: VIDIOC_DQBUF: Input/output error\n");

  // Reopens that fail publish faults of their own: not repeated.
  IrFlowSample stalled = at(4, 150);
  stalled.fault_version = 5;
  stalled.fault = fault("IR-left", "/dev/video0: lost (3 reopen attempts)", 3.8);
  EXPECT_FALSE(log.update(stalled));
  // A pair from before the newest loss is not a return.
  stalled.now_ns = 5 * kSecond;
  stalled.back_ns = 3 * kSecond;
  EXPECT_FALSE(log.update(stalled));

  IrFlowSample back = at(6, 200);
  back.recoveries = 4;
  back.fault_version = 5;
  back.fault = stalled.fault;
  back.back_ns = static_cast<MonoNs>(5.75 * 1e9);
  EXPECT_TRUE(log.update(back));
  // Measured from the first loss (2.5 s) to the first pair after the last (5.75 s).
  EXPECT_EQ(contents(out),
            "fabmarkd: IR-left lost: /dev/video0: VIDIOC_DQBUF: Input/output error\n"
            "fabmarkd: IR pairs again 3.25 s after the loss; 4 camera restarts so far\n");
  back.now_ns = 7 * kSecond;
  back.pairs = 260;
  EXPECT_TRUE(log.update(back));
  EXPECT_EQ(contents(out).size(), 143u);  // the two lines above, nothing more
  std::fclose(out);
}

TEST(IrFlowLog, ALossAndItsReturnWithinOnePingAreBothTold) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  IrFlowLog log(at(0, 0), out);
  IrFlowSample s = at(1, 40);
  s.fault_version = 1;
  s.fault = fault("IR-right", "/dev/video2: gone", 0.4);
  s.back_ns = static_cast<MonoNs>(0.5 * 1e9);
  s.recoveries = 1;
  EXPECT_TRUE(log.update(s));
  EXPECT_EQ(contents(out),
            "fabmarkd: IR-right lost: /dev/video2: gone\n"
            "fabmarkd: IR pairs again 0.10 s after the loss; 1 camera restarts so far\n");
  std::fclose(out);
}

TEST(IrFlowLog, PairsThatStopWithoutALostCameraAreTimeouts) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  IrFlowLog log(at(0, 0), out);
  EXPECT_TRUE(log.update(at(1, 60)));
  EXPECT_FALSE(log.update(at(2.5, 60)));
  EXPECT_FALSE(log.update(at(3.5, 60)));  // told once
  EXPECT_TRUE(log.update(at(4.5, 90)));
  EXPECT_EQ(contents(out),
            "fabmarkd: no IR pairs for 1.5 s; no camera reported lost, the frames time out\n"
            "fabmarkd: IR pairs again after 3.5 s\n");
  std::fclose(out);
}

}  // namespace
}  // namespace fabmark::cli
