// SPDX-License-Identifier: MIT
// fabmarkd's scan-out copy: what the projector's CRTC scanned out, read back
// through the card's writeback connector at a fixed period and written as a
// binary PPM (P6), atomically, for a person or a bench to look at. It runs on a
// thread of its own, off the frame loop: the loop only carries the request in
// its next page flip (drivers/drm/drm_projector.hpp).
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "drivers/drm/drm_projector.hpp"
#include "platform/status.hpp"

namespace fabmark::cli {

// The copy as a binary PPM: "P6\n<w> <h>\n255\n" then R, G, B per pixel.
std::string scanout_ppm(const drivers::drm::DrmProjector::ScanoutCopy& copy);

class ScanoutCopier {
 public:
  // Checks that `path`'s folder takes files before the loop starts (a bad path is
  // a configuration error, not something to find out a period later).
  static Result<std::unique_ptr<ScanoutCopier>> start(drivers::drm::DrmProjector& projector, std::string path,
                                                      double period_s);
  ~ScanoutCopier();  // stops and joins the thread
  ScanoutCopier(const ScanoutCopier&) = delete;
  ScanoutCopier& operator=(const ScanoutCopier&) = delete;

  [[nodiscard]] int written() const noexcept { return written_.load(); }

 private:
  ScanoutCopier(drivers::drm::DrmProjector& projector, std::string path, double period_s)
      : projector_(projector), path_(std::move(path)), period_s_(period_s) {}
  void run();

  drivers::drm::DrmProjector& projector_;
  std::string path_;
  double period_s_;
  std::atomic<bool> stop_{false};
  std::atomic<int> written_{0};
  std::thread thread_;
};

}  // namespace fabmark::cli
