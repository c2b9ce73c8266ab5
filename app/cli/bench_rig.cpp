// SPDX-License-Identifier: MIT
// Reading the bench rig file; every rejected field is named with what was expected.
#include "app/cli/bench_rig.hpp"

#include <sys/stat.h>

#include <opencv2/core.hpp>

#include "drivers/v4l2/v4l2_format.hpp"

namespace fabmark::cli {
namespace {

struct Reader {
  const std::string& file;
  Status error;

  std::string text(const cv::FileNode& n, const char* key, const std::string& fallback, const std::string& where) {
    const cv::FileNode v = n[key];
    if (v.empty()) return fallback;
    if (!v.isString()) fail(where, key, "a string");
    return v.isString() ? static_cast<std::string>(v) : fallback;
  }
  double number(const cv::FileNode& n, const char* key, double fallback, double min, double max,
                const std::string& where) {
    const cv::FileNode v = n[key];
    if (v.empty()) return fallback;
    if (!v.isReal() && !v.isInt()) {
      fail(where, key, "a number");
      return fallback;
    }
    const double d = static_cast<double>(v);
    if (d < min || d > max) {
      char range[96];
      std::snprintf(range, sizeof range, "a number in [%g, %g], got %g", min, max, d);
      fail(where, key, range);
    }
    return d;
  }
  void fail(const std::string& where, const char* key, const char* expected) {
    if (error.is_ok())
      error = Status::error(ErrorCode::invalid_argument, "%s: %s.%s: expected %s", file.c_str(), where.c_str(), key,
                            expected);
  }
};

}  // namespace

Result<BenchRig> load_bench_rig(const std::string& path) {
  struct stat st {};
  // Checked here: OpenCV would log its own error line for a missing file.
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    return Status::error(ErrorCode::not_found, "%s: no such rig file", path.c_str());
  cv::FileStorage fs;
  try {
    // OpenCV reports YAML syntax errors by exception; they stop here.
    if (!fs.open(path, cv::FileStorage::READ))
      return Status::error(ErrorCode::not_found, "%s: cannot open the rig file", path.c_str());
  } catch (const cv::Exception& e) {
    return Status::error(ErrorCode::parse_error, "%s: %s", path.c_str(), e.msg.c_str());
  }
  BenchRig rig;
  Reader r{path, Status::ok()};
  const cv::FileNode cams = fs["cameras"];
  if (!cams.empty() && !cams.isSeq()) r.fail("cameras", "", "a list of cameras");
  if (cams.isSeq()) {
    for (int i = 0; i < static_cast<int>(cams.size()); ++i) {
      const cv::FileNode c = cams[i];
      const std::string where = "cameras[" + std::to_string(i) + "]";
      BenchCamera cam;
      cam.name = r.text(c, "name", "camera" + std::to_string(i), where);
      auto& cfg = cam.config;
      cfg.path = r.text(c, "path", "", where);
      if (cfg.path.empty()) r.fail(where, "path", "a device path like /dev/video0 or /dev/v4l/by-id/...");
      cfg.mode.width = static_cast<int>(r.number(c, "width", 640, 1, 16384, where));
      cfg.mode.height = static_cast<int>(r.number(c, "height", 480, 1, 16384, where));
      const std::string format = r.text(c, "format", "GREY", where);
      const auto f = drivers::v4l2::parse_format(format.c_str());
      if (!f) r.fail(where, "format", ("GREY, Y10, Y16, YUYV, RGB3 or BGR3, got '" + format + "'").c_str());
      cfg.mode.format = f.value_or(hal::PixelFormat::grey);
      cfg.mode.frame_interval_s = r.number(c, "interval_s", 1.0 / 30.0, 1e-4, 10.0, where);
      cfg.buffer_count = static_cast<int>(r.number(c, "buffers", 4, 2, 32, where));
      cfg.input = static_cast<int>(r.number(c, "input", -1, -1, 255, where));
      const double exposure = r.number(c, "exposure_us", -1, -1, 1e7, where);
      if (exposure >= 0) cfg.exposure_us = static_cast<int>(exposure);
      const double gain = r.number(c, "gain", -1, -1, 1e6, where);
      if (gain >= 0) cfg.gain = static_cast<int>(gain);
      rig.cameras.push_back(std::move(cam));
    }
  }
  const cv::FileNode s = fs["strobe"];
  if (!s.empty()) {
    drivers::gpiod::GpiodStrobeConfig cfg;
    cfg.strobe.chip = r.text(s, "chip", "gpiochip0", "strobe");
    cfg.strobe.name = r.text(s, "line", "", "strobe");
    cfg.strobe.offset = static_cast<int>(r.number(s, "offset", -1, -1, 65535, "strobe"));
    cfg.strobe.active_low = r.number(s, "active_low", 0, 0, 1, "strobe") != 0;
    if (cfg.strobe.name.empty() && cfg.strobe.offset < 0) r.fail("strobe", "line", "a line name or an offset");
    cfg.consumer = r.text(s, "consumer", "fabmark-bench", "strobe");
    const std::string trigger = r.text(s, "trigger_line", "", "strobe");
    const int trigger_offset = static_cast<int>(r.number(s, "trigger_offset", -1, -1, 65535, "strobe"));
    if (!trigger.empty() || trigger_offset >= 0)
      cfg.trigger = drivers::gpiod::LineSpec{r.text(s, "trigger_chip", cfg.strobe.chip, "strobe"), trigger,
                                             trigger_offset, false};
    rig.pulse.width_ns = ms_to_ns(r.number(s, "width_ms", 2.0, 0.001, 20.0, "strobe"));
    rig.pulse.delay_ns = ms_to_ns(r.number(s, "delay_ms", 0.0, 0.0, 100.0, "strobe"));
    rig.strobe = cfg;
  }
  const cv::FileNode p = fs["projector"];
  if (!p.empty()) {
    drivers::drm::DrmConfig cfg;
    cfg.card = r.text(p, "card", cfg.card, "projector");
    cfg.connector = r.text(p, "connector", "", "projector");
    cfg.width = static_cast<int>(r.number(p, "width", 0, 0, 16384, "projector"));
    cfg.height = static_cast<int>(r.number(p, "height", 0, 0, 16384, "projector"));
    cfg.refresh_hz = r.number(p, "refresh_hz", 0, 0, 1000, "projector");
    cfg.buffers = static_cast<int>(r.number(p, "buffers", 2, 2, 3, "projector"));
    cfg.allow_atomic = r.number(p, "atomic", 1, 0, 1, "projector") != 0;
    rig.projector = cfg;
  }
  if (!r.error.is_ok()) return r.error;
  if (rig.cameras.empty() && !rig.strobe && !rig.projector)
    return Status::error(ErrorCode::invalid_argument, "%s: expected at least one of cameras, strobe, projector",
                         path.c_str());
  return rig;
}

}  // namespace fabmark::cli
