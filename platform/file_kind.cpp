// SPDX-License-Identifier: MIT
#include "platform/file_kind.hpp"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>

namespace fabmark {
namespace {

std::string base_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

struct DirCloser {
  void operator()(DIR* d) const noexcept { ::closedir(d); }  // read-only: nothing to report
};
using DirHandle = std::unique_ptr<DIR, DirCloser>;

// mkstemp replaces XXXXXX with letters and digits.
bool is_temporary_of(const std::string& entry, const std::string& base) {
  const std::string head = base + ".tmp.";
  if (entry.size() != head.size() + 6 || entry.compare(0, head.size(), head) != 0) return false;
  for (std::size_t i = head.size(); i < entry.size(); ++i) {
    const char c = entry[i];
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) return false;
  }
  return true;
}

Status check_directory_writable(const std::string& dir, const std::string& for_path) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    if (errno == ENOENT)
      return Status::error(ErrorCode::not_found, "%s: the folder %s does not exist", for_path.c_str(), dir.c_str());
    return Status::error(ErrorCode::io_error, "%s: the folder %s: %s", for_path.c_str(), dir.c_str(),
                         std::strerror(errno));
  }
  if (!S_ISDIR(st.st_mode)) {
    return Status::error(ErrorCode::invalid_argument, "%s: %s is %s, not a folder", for_path.c_str(), dir.c_str(),
                         file_kind(st.st_mode));
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    return Status::error(ErrorCode::io_error, "%s: the folder %s is not writable: %s", for_path.c_str(), dir.c_str(),
                         std::strerror(errno));
  }
  return Status::ok();
}

}  // namespace

Status errno_status(const char* what, const std::string& path) {
  const int e = errno;
  return Status::error(e == ENOENT ? ErrorCode::not_found : ErrorCode::io_error, "%s: %s failed: %s", path.c_str(),
                       what, std::strerror(e));
}

std::string lower_extension(const std::string& path) {
  const auto slash = path.rfind('/');
  const auto dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

const char* file_kind(mode_t mode) noexcept {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

Result<std::string> output_destination(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return path;  // a new file
    return errno_status("lstat", path);
  }
  std::string target = path;
  if (S_ISLNK(st.st_mode)) {
    const std::unique_ptr<char, void (*)(void*)> resolved(::realpath(path.c_str(), nullptr), &std::free);
    if (!resolved) {
      return Status::error(ErrorCode::invalid_argument,
                           "%s: a symbolic link whose target cannot be resolved (%s); fabmark writes through a link "
                           "only to an existing file",
                           path.c_str(), std::strerror(errno));
    }
    target = resolved.get();
    if (::stat(target.c_str(), &st) != 0) return errno_status("stat", target);
  }
  if (!S_ISREG(st.st_mode)) {
    return Status::error(ErrorCode::invalid_argument, "%s: is %s; fabmark replaces only regular files", path.c_str(),
                         file_kind(st.st_mode));
  }
  return target;
}

Status check_output_file(const std::string& path) {
  auto target = output_destination(path);
  if (!target) return target.status();
  return check_directory_writable(directory_of(*target), path);
}

Status prepare_report_folder(const std::string& dir, bool replace) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) return errno_status("stat", dir);
    if (::mkdir(dir.c_str(), 0755) != 0)
      return Status::error(ErrorCode::io_error, "%s: cannot create the report folder: %s", dir.c_str(),
                           std::strerror(errno));
    return Status::ok();
  }
  if (!S_ISDIR(st.st_mode)) {
    return Status::error(ErrorCode::invalid_argument, "%s: is %s, not a report folder", dir.c_str(),
                         file_kind(st.st_mode));
  }
  FABMARK_TRY(check_directory_writable(dir, dir));
  if (replace) return Status::ok();
  DirHandle d(::opendir(dir.c_str()));
  if (!d) return errno_status("opendir", dir);
  errno = 0;
  while (const dirent* e = ::readdir(d.get())) {
    if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0) continue;
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the report folder exists and is not empty (it holds %s); give --force to replace its "
                         "files, or name a new folder",
                         dir.c_str(), e->d_name);
  }
  if (errno != 0) return errno_status("readdir", dir);
  return Status::ok();
}

Result<int> remove_stale_temporaries(const std::string& path, double min_age_s) {
  const std::string dir = directory_of(path);
  const std::string base = base_of(path);
  DirHandle d(::opendir(dir.c_str()));
  if (!d) {
    if (errno == ENOENT)
      return Status::error(ErrorCode::not_found, "%s: the folder %s does not exist", path.c_str(), dir.c_str());
    return Status::error(ErrorCode::io_error, "%s: the folder %s: %s", path.c_str(), dir.c_str(), std::strerror(errno));
  }
  timespec now{};
  if (::clock_gettime(CLOCK_REALTIME, &now) != 0) return errno_status("clock_gettime", dir);
  int removed = 0;
  for (;;) {
    errno = 0;
    const dirent* e = ::readdir(d.get());
    if (e == nullptr) {
      if (errno != 0) return errno_status("readdir", dir);
      break;
    }
    if (!is_temporary_of(e->d_name, base)) continue;
    const std::string stale = dir + "/" + e->d_name;
    struct stat st {};
    if (::lstat(stale.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;  // gone meanwhile, or not ours
    if (static_cast<double>(now.tv_sec - st.st_mtim.tv_sec) < min_age_s) continue;
    if (::unlink(stale.c_str()) != 0 && errno != ENOENT) {
      return Status::error(ErrorCode::io_error,
                           "%s: a temporary file an interrupted write left cannot be removed (%s); remove it by hand",
                           stale.c_str(), std::strerror(errno));
    }
    ++removed;
  }
  return removed;
}

}  // namespace fabmark
