// SPDX-License-Identifier: MIT
#include "app/cli/scanout_copy.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "platform/atomic_file.hpp"

namespace fabmark::cli {

std::string scanout_ppm(const drivers::drm::DrmProjector::ScanoutCopy& copy) {
  char header[64];
  const int n = std::snprintf(header, sizeof header, "P6\n%d %d\n255\n", copy.width, copy.height);
  std::string out(header, static_cast<std::size_t>(n));
  out.resize(out.size() + static_cast<std::size_t>(copy.width) * copy.height * 3);
  char* dst = out.data() + n;
  for (int y = 0; y < copy.height; ++y) {
    const std::byte* line = copy.pixels + static_cast<std::ptrdiff_t>(y) * copy.stride;
    for (int x = 0; x < copy.width; ++x, dst += 3) {
      const std::byte* px = line + static_cast<std::ptrdiff_t>(x) * 4;  // B, G, R, X
      dst[0] = static_cast<char>(px[2]);
      dst[1] = static_cast<char>(px[1]);
      dst[2] = static_cast<char>(px[0]);
    }
  }
  return out;
}

Result<std::unique_ptr<ScanoutCopier>> ScanoutCopier::start(drivers::drm::DrmProjector& projector, std::string path,
                                                            double period_s) {
  if (!projector.can_copy_scanout())
    return Status::error(ErrorCode::unsupported, "scanout_copy: the projector has no writeback connector attached");
  const std::size_t slash = path.rfind('/');
  const std::string folder = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    return Status::error(ErrorCode::invalid_argument, "scanout_copy: '%s': cannot write into the folder '%s': %s",
                         path.c_str(), folder.c_str(), std::strerror(errno));
  std::unique_ptr<ScanoutCopier> c(new ScanoutCopier(projector, std::move(path), period_s));
  c->thread_ = std::thread([p = c.get()] { p->run(); });
  return c;
}

ScanoutCopier::~ScanoutCopier() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ScanoutCopier::run() {
  using Clock = std::chrono::steady_clock;
  auto next = Clock::now();
  Status last_error;
  while (!stop_.load()) {
    next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s_));
    while (!stop_.load() && Clock::now() < next) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (stop_.load() || !projector_.request_scanout_copy()) continue;
    // A frame is presented within a period of the loop; the fence follows within a vblank.
    auto copy = projector_.wait_scanout_copy(2000);
    Status s = copy ? write_file_atomic(path_, scanout_ppm(*copy)) : copy.status();
    projector_.release_scanout_copy();
    if (s) {
      ++written_;
    } else if (std::strcmp(s.c_str(), last_error.c_str()) != 0) {
      // Said once per kind of failure: the copy is a diagnostic, the projection goes on.
      std::fprintf(stderr, "fabmarkd: %s\n", s.c_str());
    }
    last_error = s;
  }
}

}  // namespace fabmark::cli
