// SPDX-License-Identifier: MIT
// The bench's check log: each check prints one "[hil] ok|FAIL ..." line on the
// guest console, and finish() prints "HIL-PASS NAME" or "HIL-FAIL NAME" at line
// start for toolchain/hil/boot to grep. No gtest: the binary runs static in a
// busybox initramfs with nothing but the kernel around it.
#pragma once

#include <cstdarg>
#include <cstdio>

namespace fabmark::hil {

class Checks {
 public:
  explicit Checks(const char* name) : name_(name) {}

  [[gnu::format(printf, 3, 4)]] bool expect(bool ok, const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::printf("[hil] %s ", ok ? "ok  " : "FAIL");
    std::vprintf(format, args);
    std::printf("\n");
    std::fflush(stdout);
    va_end(args);
    if (!ok) ++failures_;
    return ok;
  }
  [[gnu::format(printf, 2, 3)]] void note(const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::printf("[hil] note ");
    std::vprintf(format, args);
    std::printf("\n");
    std::fflush(stdout);
    va_end(args);
  }
  int finish() const {
    std::printf("%s %s (%d failed)\n", failures_ == 0 ? "HIL-PASS" : "HIL-FAIL", name_, failures_);
    std::fflush(stdout);
    return failures_ == 0 ? 0 : 1;
  }

 private:
  const char* name_;
  int failures_ = 0;
};

}  // namespace fabmark::hil
