// SPDX-License-Identifier: MIT
#include "platform/sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace fabmark {

Result<SdNotifier> SdNotifier::from_environment() {
  SdNotifier n;
  const char* usec = std::getenv("WATCHDOG_USEC");
  if (usec != nullptr) n.watchdog_s_ = std::strtod(usec, nullptr) * 1e-6;
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || *path == '\0') return n;
  n.address_ = path;
  if ((n.address_[0] != '/' && n.address_[0] != '@') || n.address_.size() >= sizeof(sockaddr_un::sun_path)) {
    return Status::error(ErrorCode::invalid_argument,
                         "NOTIFY_SOCKET=%s: expected an absolute path or @abstract name shorter than %zu bytes", path,
                         sizeof(sockaddr_un::sun_path));
  }
  n.fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (n.fd_ < 0) {
    return Status::error(ErrorCode::io_error, "sd_notify: socket(AF_UNIX, SOCK_DGRAM): %s", std::strerror(errno));
  }
  return n;
}

SdNotifier::SdNotifier(SdNotifier&& other) noexcept
    : fd_(other.fd_), address_(std::move(other.address_)), watchdog_s_(other.watchdog_s_) {
  other.fd_ = -1;
}

SdNotifier::~SdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

Status SdNotifier::notify(std::string_view message) const {
  if (fd_ < 0) return Status::ok();
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, address_.data(), address_.size());
  socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size());
  if (address_[0] == '@') {
    addr.sun_path[0] = '\0';  // abstract namespace: no terminating NUL counted
  } else {
    len += 1;
  }
  const ssize_t sent =
      ::sendto(fd_, message.data(), message.size(), MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&addr), len);
  if (sent < 0 || static_cast<std::size_t>(sent) != message.size()) {
    return Status::error(ErrorCode::io_error, "sd_notify: sendto %s: %s", address_.c_str(),
                         sent < 0 ? std::strerror(errno) : "short write");
  }
  return Status::ok();
}

}  // namespace fabmark
