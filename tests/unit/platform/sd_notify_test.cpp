// SPDX-License-Identifier: MIT
#include "platform/sd_notify.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace fabmark {
namespace {

TEST(SdNotify, SendsTheExactDatagramToTheAbstractSocket) {
  const std::string name = "@fabmark-test-" + std::to_string(::getpid());
  const int rx = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(rx, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path + 1, name.data() + 1, name.size() - 1);
  ASSERT_EQ(::bind(rx, reinterpret_cast<sockaddr*>(&addr),
                   static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())),
            0);
  ::setenv("NOTIFY_SOCKET", name.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  auto n = SdNotifier::from_environment();
  ASSERT_TRUE(n.is_ok()) << n.status().message();
  EXPECT_TRUE(n->active());
  EXPECT_DOUBLE_EQ(n->watchdog_s(), 2.0);
  ASSERT_TRUE(n->notify("READY=1\nSTATUS=tracking").is_ok());
  char buf[64] = {};
  const ssize_t got = ::recv(rx, buf, sizeof buf, 0);
  EXPECT_EQ(std::string(buf, static_cast<std::size_t>(got)), "READY=1\nSTATUS=tracking");
  ::close(rx);
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
}

TEST(SdNotify, WithoutSystemdItIsANoOpAndBadAddressesAreRefused) {
  ::unsetenv("NOTIFY_SOCKET");
  auto n = SdNotifier::from_environment();
  ASSERT_TRUE(n.is_ok());
  EXPECT_FALSE(n->active());
  EXPECT_TRUE(n->notify("READY=1").is_ok());
  ::setenv("NOTIFY_SOCKET", "relative/path", 1);
  EXPECT_FALSE(SdNotifier::from_environment().is_ok());
  ::unsetenv("NOTIFY_SOCKET");
}

}  // namespace
}  // namespace fabmark
