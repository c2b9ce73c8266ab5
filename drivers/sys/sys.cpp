// SPDX-License-Identifier: MIT
// RealSys: the libc calls behind Sys, and the errno-to-Status mapping.
#include "drivers/sys/sys.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fabmark::drivers {

int RealSys::open(const char* path, int flags) { return ::open(path, flags | O_CLOEXEC); }
int RealSys::close(int fd) { return ::close(fd); }
int RealSys::ioctl(int fd, unsigned long request, void* arg) { return ::ioctl(fd, request, arg); }
int RealSys::poll(pollfd* fds, nfds_t count, int timeout_ms) { return ::poll(fds, count, timeout_ms); }
ssize_t RealSys::read(int fd, void* buffer, std::size_t size) { return ::read(fd, buffer, size); }
void* RealSys::mmap(std::size_t length, int prot, int flags, int fd, off_t offset) {
  return ::mmap(nullptr, length, prot, flags, fd, offset);
}
int RealSys::munmap(void* address, std::size_t length) { return ::munmap(address, length); }
MonoNs RealSys::now_ns() { return monotonic_now_ns(); }

void RealSys::sleep_until_ns(MonoNs when_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(when_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(when_ns % 1'000'000'000);
  // Absolute deadline: a signal's EINTR just resumes toward the same instant.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

ErrorCode error_code_for_errno(int err) noexcept {
  switch (err) {
    case ENODEV:
    case ENXIO:
    case ESHUTDOWN: return ErrorCode::device_lost;
    case EBUSY:
    case EAGAIN: return ErrorCode::busy;
    case ENOENT: return ErrorCode::not_found;
    case EINVAL:
    case ERANGE: return ErrorCode::invalid_argument;
    case ENOTTY:
    case EOPNOTSUPP: return ErrorCode::unsupported;
    case ETIMEDOUT: return ErrorCode::timeout;
    default: return ErrorCode::io_error;
  }
}

Status sys_error(const char* device, const char* call, int err) noexcept {
  char text[96];
  // GNU strerror_r returns a pointer that may or may not be `text`.
  const char* reason = strerror_r(err, text, sizeof text);
  return Status::error(error_code_for_errno(err), "%s: %s: %s", device, call, reason);
}

int xioctl(Sys& sys, int fd, unsigned long request, void* arg) noexcept {
  int r = 0;
  // Bounded: a signal storm is not a reason to spin forever on the frame path.
  for (int attempt = 0; attempt < 16; ++attempt) {
    r = sys.ioctl(fd, request, arg);
    if (r != -1 || errno != EINTR) return r;
  }
  return r;
}

void UniqueFd::reset() noexcept {
  if (fd_ >= 0 && sys_ != nullptr) sys_->close(fd_);  // nothing useful to do if close fails
  fd_ = -1;
}

void Mapping::reset() noexcept {
  if (address_ != nullptr && sys_ != nullptr) sys_->munmap(address_, length_);
  address_ = nullptr;
  length_ = 0;
}

}  // namespace fabmark::drivers
