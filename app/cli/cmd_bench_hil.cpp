// SPDX-License-Identifier: MIT
// `fabmark bench hil RIG.yaml [--frames N]`: opens the real devices a rig file
// names and measures what the pipeline's timing rests on: each camera's frame
// interval and jitter, the stereo pair's exposure skew, strobe-to-exposure
// alignment, the projector's page-flip interval and jitter, and the latency from
// a frame's exposure to the vblank that shows the answer.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/bench_histogram.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/hardware_rig.hpp"
#include "app/rig/rig_file.hpp"
#include "drivers/drm/drm_projector.hpp"
#include "drivers/gpiod/gpiod_strobe.hpp"
#include "drivers/sys/sys.hpp"
#include "drivers/v4l2/v4l2_camera.hpp"

namespace fabmark::cli {
namespace {

struct Series {
  const char* unit = "ms";
  std::vector<double> values;

  void add(double v) { values.push_back(v); }
  [[nodiscard]] double mean() const {
    double s = 0;
    for (double v : values) s += v;
    return values.empty() ? 0 : s / static_cast<double>(values.size());
  }
  [[nodiscard]] double jitter() const {  // standard deviation
    if (values.size() < 2) return 0;
    const double m = mean();
    double s = 0;
    for (double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size() - 1));
  }
};

void row(const std::string& name, const Series& s) {
  if (s.values.empty()) {
    std::printf("  %-40s %6s\n", name.c_str(), "-");
    return;
  }
  const auto [lo, hi] = std::minmax_element(s.values.begin(), s.values.end());
  std::printf("  %-40s %6zu %10.3f %10.3f %10.3f %10.3f %s\n", name.c_str(), s.values.size(), s.mean(), s.jitter(), *lo,
              *hi, s.unit);
}

int usage() {
  std::fprintf(stderr,
               "usage: fabmark bench hil RIG.yaml [--frames N] [--png HISTOGRAMS.png]\n"
               "  RIG.yaml lists cameras, strobe and projector (keys in drivers/README.md)\n");
  return 2;
}

// The devices the rig file lists, opened as the appliance opens them.
struct Devices {
  std::unique_ptr<HardwareRig> rig;
  std::vector<drivers::v4l2::V4l2Camera*> cameras;  // in rig-file order: ir_left, ir_right, rgb
  std::vector<std::string> names;
  drivers::gpiod::GpiodStrobe* strobe = nullptr;
  drivers::drm::DrmProjector* projector = nullptr;
  drivers::RealSys sys;  // the clock the measurements read
};

Status open_devices(const rig::RigDevices& listed, const std::string& file, Devices& d) {
  // The bench measures whatever is listed; nothing is required.
  auto r = HardwareRig::open_real(listed, file, HardwareRigNeeds{false, false, false, false});
  if (!r) return r.status();
  d.rig = std::move(*r);
  std::printf("%s", d.rig->summary().c_str());
  const std::pair<const char*, drivers::v4l2::V4l2Camera*> cams[] = {
      {"ir_left", d.rig->ir_left()}, {"ir_right", d.rig->ir_right()}, {"rgb", d.rig->rgb()}};
  for (const auto& [name, cam] : cams) {
    if (cam == nullptr) continue;
    d.cameras.push_back(cam);
    d.names.emplace_back(name);
  }
  d.strobe = d.rig->strobe();
  d.projector = d.rig->projector();
  return Status::ok();
}

// Fills the back buffer with one grey level so a camera could see the flip.
void paint(const hal::BackBuffer& b, int level) {
  for (int y = 0; y < b.height; ++y) std::fill_n(b.line(y), static_cast<std::size_t>(b.width) * 4, std::byte(level));
}

}  // namespace

int cmd_bench_hil(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {});
  if (!args) std::fprintf(stderr, "fabmark bench hil: %s\n", args.status().c_str());
  if (!args || args->positional().size() != 1) return usage();
  if (Status s = args->reject_unknown({"frames", "png"}); !s) {
    std::fprintf(stderr, "fabmark bench hil: %s\n", s.c_str());
    return 2;
  }
  auto frames = args->integer("frames", 120, 2, 100000);
  if (!frames) {
    std::fprintf(stderr, "fabmark bench hil: %s\n", frames.status().c_str());
    return 2;
  }
  const std::string file = args->positional()[0];
  auto rig = rig::read_rig_file(file);
  if (rig && !rig->devices)
    rig = Status::error(ErrorCode::not_found, "%s: no 'devices' section: nothing to measure", file.c_str());
  if (!rig) {
    std::fprintf(stderr, "fabmark bench hil: %s\n", rig.status().c_str());
    return 1;
  }
  hal::StrobePulse pulse;
  if (rig->devices->strobe)
    pulse = hal::StrobePulse{ms_to_ns(rig->devices->strobe->width_ms), ms_to_ns(rig->devices->strobe->delay_ms)};
  Devices d;
  if (Status s = open_devices(*rig->devices, file, d); !s) {
    std::fprintf(stderr, "fabmark bench hil: %s\n", s.c_str());
    return 1;
  }
  for (auto& c : d.cameras) {
    if (Status s = c->start(); !s) {
      std::fprintf(stderr, "fabmark bench hil: %s\n", s.c_str());
      return 1;
    }
  }

  const std::size_t n_cam = d.cameras.size();
  std::vector<Series> interval(n_cam);
  std::vector<MonoNs> last_stamp(n_cam, 0);
  std::vector<std::uint32_t> last_seq(n_cam, 0);
  Series skew, strobe_align, flip_interval, latency;
  MonoNs last_vblank = 0;
  std::vector<MonoNs> stamp(n_cam, 0);
  int failures = 0;
  std::printf("measuring %lld frames...\n", *frames);
  for (long long i = 0; i < *frames && failures < 10; ++i) {
    if (d.strobe) {
      // With a trigger line this starts the exposure; free-running, it marks a moment to compare with.
      if (Status s = d.strobe->arm(pulse); !s) {
        std::fprintf(stderr, "fabmark bench hil: %s\n", s.c_str());
        ++failures;
      }
    }
    bool all = true;
    for (std::size_t k = 0; k < n_cam; ++k) {
      auto f = d.cameras[k]->wait(d.sys.now_ns() + ms_to_ns(1000));
      if (!f) {
        std::fprintf(stderr, "fabmark bench hil: %s\n", f.status().c_str());
        ++failures;
        all = false;
        continue;
      }
      stamp[k] = f->exposure_start_ns;
      if (last_stamp[k] != 0 && f->sequence > last_seq[k])
        interval[k].add(ns_to_ms(f->exposure_start_ns - last_stamp[k]) / (f->sequence - last_seq[k]));
      last_stamp[k] = f->exposure_start_ns;
      last_seq[k] = f->sequence;
      d.cameras[k]->release(*f);
    }
    if (!all) continue;
    if (n_cam >= 2) skew.add(ns_to_ms(stamp[1] - stamp[0]));
    if (d.strobe && n_cam >= 1) strobe_align.add(ns_to_ms(d.strobe->last_pulse_ns() - stamp[0]));
    if (d.projector) {
      auto b = d.projector->acquire();
      Status s = b ? d.projector->present(*b) : b.status();
      if (b) paint(*b, static_cast<int>(i * 16 % 256));
      if (s) s = d.projector->wait_vblank(d.sys.now_ns() + ms_to_ns(500));
      if (!s) {
        std::fprintf(stderr, "fabmark bench hil: %s\n", s.c_str());
        ++failures;
        continue;
      }
      const MonoNs vblank = d.projector->last_vblank_ns();
      if (last_vblank != 0) flip_interval.add(ns_to_ms(vblank - last_vblank));
      last_vblank = vblank;
      if (n_cam >= 1) latency.add(ns_to_ms(vblank - stamp[0]));
    }
  }
  for (auto& c : d.cameras) static_cast<void>(c->stop());

  std::printf("\n  %-40s %6s %10s %10s %10s %10s\n", "measurement", "n", "mean", "jitter", "min", "max");
  for (std::size_t k = 0; k < n_cam; ++k) {
    row(d.names[k] + " frame interval", interval[k]);
    std::printf("  %-40s %6llu\n", (d.names[k] + " dropped frames").c_str(),
                static_cast<unsigned long long>(d.cameras[k]->stats().dropped));
  }
  if (n_cam >= 2) row("stereo exposure skew (" + d.names[1] + " - " + d.names[0] + ")", skew);
  if (d.strobe) row("strobe rise - exposure start", strobe_align);
  if (d.projector) {
    row("page-flip interval", flip_interval);
    std::printf("  %-40s %6llu\n", "vblanks passed without a flip",
                static_cast<unsigned long long>(d.projector->stats().missed_vblanks));
    if (n_cam >= 1) row("exposure start to flip (vblank)", latency);
  }
  const std::string png = args->get("png", "");
  if (!png.empty()) {
    std::vector<HistogramSeries> plots;
    for (std::size_t k = 0; k < n_cam; ++k) plots.push_back({d.names[k] + " frame interval", interval[k].values});
    if (n_cam >= 2) plots.push_back({"stereo exposure skew", skew.values});
    if (d.strobe) plots.push_back({"strobe rise - exposure start", strobe_align.values});
    if (d.projector) {
      plots.push_back({"page-flip interval", flip_interval.values});
      if (n_cam >= 1) plots.push_back({"exposure start to flip", latency.values});
    }
    if (Status s = write_histograms(png, plots); !s) {
      std::fprintf(stderr, "fabmark bench hil: %s\n", s.c_str());
      return 1;
    }
    std::printf("\nwrote %s (%zu histograms)\n", png.c_str(), plots.size());
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace fabmark::cli
