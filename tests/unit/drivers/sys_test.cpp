// SPDX-License-Identifier: MIT
// errno to ErrorCode mapping and the "device: call: reason" message form.
#include "drivers/sys/sys.hpp"

#include <gtest/gtest.h>

#include <cerrno>

namespace fabmark::drivers {
namespace {

TEST(SysError, MapsErrnoToCodes) {
  EXPECT_EQ(error_code_for_errno(ENODEV), ErrorCode::device_lost);
  EXPECT_EQ(error_code_for_errno(EBUSY), ErrorCode::busy);
  EXPECT_EQ(error_code_for_errno(EAGAIN), ErrorCode::busy);
  EXPECT_EQ(error_code_for_errno(ENOENT), ErrorCode::not_found);
  EXPECT_EQ(error_code_for_errno(EINVAL), ErrorCode::invalid_argument);
  EXPECT_EQ(error_code_for_errno(ENOTTY), ErrorCode::unsupported);
  EXPECT_EQ(error_code_for_errno(EIO), ErrorCode::io_error);
}

TEST(SysError, MessageNamesDeviceCallAndReason) {
  const Status s = sys_error("/dev/dri/card0", "drmModePageFlip", EBUSY);
  EXPECT_EQ(s.code(), ErrorCode::busy);
  EXPECT_STREQ(s.c_str(), "/dev/dri/card0: drmModePageFlip: Device or resource busy");
}

TEST(RealSys, OpenFailureSetsErrno) {
  RealSys sys;
  EXPECT_EQ(sys.open("/nonexistent/fabmark", 0), -1);
  EXPECT_EQ(errno, ENOENT);
  const MonoNs t = sys.now_ns();
  sys.sleep_until_ns(t + 1'000'000);
  EXPECT_GE(sys.now_ns(), t + 1'000'000);
}

}  // namespace
}  // namespace fabmark::drivers
