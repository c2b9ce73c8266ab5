// SPDX-License-Identifier: MIT
// RealSys: the libc calls behind Sys, and the errno-to-Status mapping.
#include "drivers/sys/sys.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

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

namespace {

// "pid 123 (fabmarkd), pid 456 (cheese)": who has `device` open, from /proc.
void holders_of(const char* device, char* out, std::size_t cap) {
  out[0] = '\0';
  struct stat target {};
  if (::stat(device, &target) != 0) return;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return;
  std::size_t used = 0;
  int found = 0;
  while (const dirent* e = ::readdir(proc)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9' || found >= 4) continue;
    char fd_dir[300];
    std::snprintf(fd_dir, sizeof fd_dir, "/proc/%s/fd", e->d_name);
    DIR* fds = ::opendir(fd_dir);
    if (fds == nullptr) continue;  // another user's process: not ours to read
    bool holds = false;
    while (const dirent* f = ::readdir(fds)) {
      char link[600];
      std::snprintf(link, sizeof link, "%s/%s", fd_dir, f->d_name);
      struct stat st {};
      if (::stat(link, &st) == 0 && S_ISCHR(st.st_mode) && st.st_rdev == target.st_rdev) holds = true;
      if (holds) break;
    }
    ::closedir(fds);
    if (!holds) continue;
    char comm[32] = "?";
    char comm_path[300];
    std::snprintf(comm_path, sizeof comm_path, "/proc/%s/comm", e->d_name);
    if (FILE* c = std::fopen(comm_path, "r")) {
      if (std::fgets(comm, sizeof comm, c) != nullptr) comm[std::strcspn(comm, "\n")] = '\0';
      std::fclose(c);
    }
    const int n = std::snprintf(out + used, cap - used, "%spid %s (%s)", found ? ", " : "", e->d_name, comm);
    if (n < 0 || static_cast<std::size_t>(n) >= cap - used) break;
    used += static_cast<std::size_t>(n);
    ++found;
  }
  ::closedir(proc);
}

// /etc/group read by hand: getgrgid() would pull glibc's NSS into the static
// bench binaries.
void group_name(gid_t gid, char* out, std::size_t cap) {
  out[0] = '\0';
  FILE* f = std::fopen("/etc/group", "re");
  if (f == nullptr) return;
  char line[512];
  while (std::fgets(line, sizeof line, f) != nullptr) {
    char* first = std::strchr(line, ':');
    char* second = first != nullptr ? std::strchr(first + 1, ':') : nullptr;
    if (second == nullptr) continue;
    if (std::strtoul(second + 1, nullptr, 10) != gid) continue;
    const auto n = std::min(static_cast<std::size_t>(first - line), cap - 1);
    std::memcpy(out, line, n);
    out[n] = '\0';
    break;
  }
  std::fclose(f);
}

}  // namespace

Status open_error(const char* device, int err, const char* group_hint) noexcept {
  char text[96];
  const char* reason = strerror_r(err, text, sizeof text);
  if (err == EACCES || err == EPERM) {
    struct stat st {};
    char owner[64] = "";
    if (::stat(device, &st) == 0 && st.st_gid != 0) group_name(st.st_gid, owner, sizeof owner);
    const char* name = owner[0] != '\0' ? owner : group_hint;
    return Status::error(ErrorCode::io_error,
                         "%s: open: %s: add the user to group '%s' (usermod -aG %s USER, then log in "
                         "again) or install the udev rule in README.md",
                         device, reason, name, name);
  }
  if (err == EBUSY) {
    char who[160];
    holders_of(device, who, sizeof who);
    return Status::error(ErrorCode::busy, "%s: open: %s: held by %s", device, reason,
                         who[0] ? who : "another process (fuser -v shows which)");
  }
  if (err == ENOENT || err == ENODEV || err == ENXIO)
    return Status::error(error_code_for_errno(err), "%s: open: %s: is the device plugged in and its driver loaded?",
                         device, reason);
  return sys_error(device, "open", err);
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
