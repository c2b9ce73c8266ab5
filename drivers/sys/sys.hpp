// SPDX-License-Identifier: MIT
// The system calls the drivers make, behind one small interface so unit tests can
// stand in for the kernel (a fake V4L2 device, an ioctl that fails with ENODEV)
// and for time (back-off without sleeping). Calls follow libc's convention: -1 (or
// MAP_FAILED) with errno set; sys_error() turns errno into a Status that names the
// device, the call and the kernel's reason.
#pragma once

#include <poll.h>
#include <sys/types.h>

#include <cstddef>
#include <utility>

#include "platform/clock.hpp"
#include "platform/status.hpp"

namespace fabmark::drivers {

class Sys {
 public:
  virtual ~Sys() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual int poll(pollfd* fds, nfds_t count, int timeout_ms) = 0;
  virtual ssize_t read(int fd, void* buffer, std::size_t size) = 0;
  virtual void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
  virtual MonoNs now_ns() = 0;
  // Sleeps until the CLOCK_MONOTONIC instant (no-op if it has passed).
  virtual void sleep_until_ns(MonoNs when_ns) = 0;
};

// The kernel itself.
class RealSys final : public Sys {
 public:
  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override;
  ssize_t read(int fd, void* buffer, std::size_t size) override;
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* address, std::size_t length) override;
  MonoNs now_ns() override;
  void sleep_until_ns(MonoNs when_ns) override;
};

// ENODEV/ENXIO/EIO after unplug -> device_lost, EBUSY/EAGAIN -> busy, ENOENT ->
// not_found, EINVAL/ERANGE -> invalid_argument, ENOTTY/EOPNOTSUPP -> unsupported.
ErrorCode error_code_for_errno(int err) noexcept;
// "DEVICE: CALL: strerror(err)" with the code error_code_for_errno(err) picks.
Status sys_error(const char* device, const char* call, int err) noexcept;

// open() failed with `err`: the kernel's reason and what a person can do about it.
// EACCES names the group that owns the node (`group_hint` when it cannot be read);
// EBUSY names the processes holding the node, as /proc/PID/fd shows them; ENOENT
// asks whether the device is plugged in. Cold path only: it reads /proc and /etc.
Status open_error(const char* device, int err, const char* group_hint) noexcept;

// ioctl() retried on EINTR (a signal arriving mid-call is not a device error).
int xioctl(Sys& sys, int fd, unsigned long request, void* arg) noexcept;

// An owned file descriptor, closed through the Sys that opened it.
class UniqueFd {
 public:
  UniqueFd() = default;
  UniqueFd(Sys& sys, int fd) noexcept : sys_(&sys), fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : sys_(o.sys_), fd_(std::exchange(o.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept {
    if (this != &o) {
      reset();
      sys_ = o.sys_;
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }

  [[nodiscard]] int get() const noexcept { return fd_; }
  [[nodiscard]] bool valid() const noexcept { return fd_ >= 0; }
  void reset() noexcept;

 private:
  Sys* sys_ = nullptr;
  int fd_ = -1;
};

// An owned memory mapping (a V4L2 buffer, a DRM dumb buffer).
class Mapping {
 public:
  Mapping() = default;
  Mapping(Sys& sys, void* address, std::size_t length) noexcept : sys_(&sys), address_(address), length_(length) {}
  Mapping(Mapping&& o) noexcept
      : sys_(o.sys_), address_(std::exchange(o.address_, nullptr)), length_(std::exchange(o.length_, 0)) {}
  Mapping& operator=(Mapping&& o) noexcept {
    if (this != &o) {
      reset();
      sys_ = o.sys_;
      address_ = std::exchange(o.address_, nullptr);
      length_ = std::exchange(o.length_, 0);
    }
    return *this;
  }
  Mapping(const Mapping&) = delete;
  Mapping& operator=(const Mapping&) = delete;
  ~Mapping() { reset(); }

  [[nodiscard]] std::byte* data() const noexcept { return static_cast<std::byte*>(address_); }
  [[nodiscard]] std::size_t size() const noexcept { return length_; }
  void reset() noexcept;

 private:
  Sys* sys_ = nullptr;
  void* address_ = nullptr;
  std::size_t length_ = 0;
};

}  // namespace fabmark::drivers
