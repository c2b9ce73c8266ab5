// SPDX-License-Identifier: MIT
#include "platform/atomic_file.hpp"

#include "platform/file_kind.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fabmark {
namespace {

// A temporary file this old is no write in progress (a write of the largest
// file fabmark makes takes seconds) but one a killed process left.
constexpr double kStaleTemporaryAgeS = 60;

}  // namespace

Status write_file_atomic(const std::string& path_given, std::span<const unsigned char> bytes, unsigned mode) {
  auto destination = output_destination(path_given);
  if (!destination) return destination.status();
  const std::string& path = *destination;
  if (auto stale = remove_stale_temporaries(path, kStaleTemporaryAgeS); !stale) return stale.status();
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = mkstemp(tmp.data());
  if (fd < 0) return errno_status("creating a temporary file (mkstemp)", tmp);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Status s = errno_status("write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return s;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0 || ::fsync(fd) != 0) {
    Status s = errno_status("fsync", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return s;
  }
  if (::close(fd) != 0) {
    Status s = errno_status("close", tmp);
    ::unlink(tmp.c_str());
    return s;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    Status s = errno_status("rename into place", path);
    ::unlink(tmp.c_str());
    return s;
  }
  // The rename is durable only once the directory entry is on disk.
  const std::string dir = directory_of(path);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // best effort: some filesystems refuse fsync on directories
    ::close(dfd);
  }
  return Status::ok();
}

Status write_file_atomic(const std::string& path, std::string_view text, unsigned mode) {
  return write_file_atomic(
      path, std::span<const unsigned char>(reinterpret_cast<const unsigned char*>(text.data()), text.size()), mode);
}

Result<std::string> read_file(const std::string& path, std::size_t max_bytes) {
  // stat first: opening a FIFO for reading blocks until a writer comes, and a
  // device may do something on open. The fstat after the open closes the race
  // with a file swapped in between; O_NONBLOCK makes that open return at once.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno_status("open", path);  // the first step of opening it
  if (!S_ISREG(st.st_mode)) {
    return Status::error(ErrorCode::invalid_argument, "%s: is %s; fabmark reads only regular files", path.c_str(),
                         file_kind(st.st_mode));
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return errno_status("open", path);
  if (::fstat(fd, &st) != 0) {
    Status s = errno_status("fstat", path);
    ::close(fd);
    return s;
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::error(ErrorCode::invalid_argument, "%s: is %s; fabmark reads only regular files", path.c_str(),
                         file_kind(st.st_mode));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    Status s = errno_status("fcntl (clearing O_NONBLOCK)", path);
    ::close(fd);
    return s;
  }
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return Status::error(ErrorCode::out_of_range, "%s: file is %lld bytes; the limit for this file is %zu bytes",
                         path.c_str(), static_cast<long long>(st.st_size), max_bytes);
  }
  std::string data(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::read(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Status s = errno_status("read", path);
      ::close(fd);
      return s;
    }
    if (n == 0) break;  // file shrank while we read it
    done += static_cast<std::size_t>(n);
  }
  data.resize(done);
  ::close(fd);
  return data;
}

}  // namespace fabmark
