// SPDX-License-Identifier: MIT
// The systemd notification protocol, spoken directly (no libsystemd): datagrams
// such as "READY=1", "WATCHDOG=1", "STATUS=..." sent to the AF_UNIX socket named
// by $NOTIFY_SOCKET ('@' = Linux abstract namespace). Without $NOTIFY_SOCKET (not
// started by systemd) every call is a successful no-op.
#pragma once

#include <string>
#include <string_view>

#include "platform/status.hpp"

namespace fabmark {

class SdNotifier {
 public:
  static Result<SdNotifier> from_environment();
  SdNotifier(SdNotifier&& other) noexcept;
  SdNotifier& operator=(SdNotifier&&) = delete;
  SdNotifier(const SdNotifier&) = delete;
  ~SdNotifier();

  [[nodiscard]] bool active() const noexcept { return fd_ >= 0; }
  Status notify(std::string_view message) const;
  // The watchdog interval systemd asked for ($WATCHDOG_USEC), 0 if none.
  [[nodiscard]] double watchdog_s() const noexcept { return watchdog_s_; }

 private:
  SdNotifier() = default;
  int fd_ = -1;
  std::string address_;
  double watchdog_s_ = 0;
};

}  // namespace fabmark
