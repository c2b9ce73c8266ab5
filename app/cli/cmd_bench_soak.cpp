// SPDX-License-Identifier: MIT
// `fabmark bench soak --minutes N`: the appliance's tracking loop (registration,
// cross-hairs, paced projector) left running on IR pairs pre-rendered by the
// virtual rig, as `bench loop --crosshair` runs it, for as long as a day of
// projection would. Every interval (a minute by default) it reports what drifts
// when something leaks or degrades: the resident memory (/proc/self/statm), the
// heap allocations the loop's threads made in the interval (the frame path must
// make none after start-up), the deadline misses, the frames presented and the
// share of them tracked.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <thread>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/markers/spread.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/pose_predictor.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/virtual_rig.hpp"
#include "hal/fake/fake_camera.hpp"
#include "hal/fake/fake_projector.hpp"
#include "hal/fake/fake_strobe.hpp"
#include "platform/allocation_counter.hpp"
#include "platform/clock.hpp"

namespace fabmark::cli {
namespace {

int usage() {
  std::fprintf(stderr,
               "usage: fabmark bench soak [--minutes N] [--rate HZ] [--interval-s S] [--frames-rendered N] [--json]\n"
               "  the tracking loop on replayed virtual-rig IR pairs for N minutes (default 60) at HZ (default\n"
               "  120); every S seconds (default 60) the resident memory, the heap allocations the loop made,\n"
               "  the deadline misses, the frames presented and the share tracked\n");
  return 2;
}

// Resident memory from /proc/self/statm (its second field, in pages). Read with
// open/read into a stack buffer: the sampling must not allocate either.
Result<double> resident_mib() {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::error(ErrorCode::io_error, "/proc/self/statm: open failed: %s", std::strerror(errno));
  char text[128];
  const ssize_t n = ::read(fd, text, sizeof text - 1);
  const int read_errno = errno;
  ::close(fd);
  if (n <= 0) return Status::error(ErrorCode::io_error, "/proc/self/statm: read failed: %s", std::strerror(read_errno));
  text[n] = '\0';
  unsigned long long size = 0, resident = 0;
  if (std::sscanf(text, "%llu %llu", &size, &resident) != 2)
    return Status::error(ErrorCode::parse_error, "/proc/self/statm: expected 'size resident ...', got '%s'", text);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (page <= 0) return Status::error(ErrorCode::io_error, "sysconf(_SC_PAGESIZE) failed");
  return static_cast<double>(resident) * static_cast<double>(page) / (1024.0 * 1024.0);
}

struct Sample {
  std::uint64_t frames = 0;
  std::uint64_t tracked = 0;
  std::uint64_t misses = 0;
};

// The loop's counters while it runs: appliance.hpp says they are approximate
// until run() returns (plain counters written by the processing thread); a soak
// wants their drift over minutes, not a frame's exactness.
Sample sample(const pipeline::Appliance& app) {
  const auto& st = app.stats();
  return {app.progress(), st.tracked, st.deadline_misses};
}

void sleep_until_ns(MonoNs t) {
  const timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

int cmd_bench_soak(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json"});
  if (!args) std::fprintf(stderr, "fabmark bench soak: %s\n", args.status().c_str());
  if (!args || !args->positional().empty()) return usage();
  if (Status s = args->reject_unknown({"minutes", "rate", "interval-s", "frames-rendered", "json"}); !s) {
    std::fprintf(stderr, "fabmark bench soak: %s\n", s.c_str());
    return usage();
  }
  auto minutes = args->number("minutes", 60, 0.05, 7 * 24 * 60);
  auto rate = args->number("rate", 120, 1, 1000);
  auto interval = args->number("interval-s", 60, 1, 3600);
  auto rendered = args->integer("frames-rendered", 60, 2, 2000);
  for (const Status& s : {minutes.status(), rate.status(), interval.status(), rendered.status()}) {
    if (!s) {
      std::fprintf(stderr, "fabmark bench soak: %s\n", s.c_str());
      return 2;
    }
  }
  const bool json = args->has("json");

  // The world and the replay set, as bench loop --crosshair builds them.
  const rig::VirtualWorld rig = rig::VirtualWorld::paper_default();
  auto scene = sim::default_scene(rig);
  if (!scene) {
    std::fprintf(stderr, "fabmark bench soak: %s\n", scene.status().c_str());
    return 1;
  }
  auto layout = markers::spread_markers(scene->mesh, "cone", markers::SpreadConfig{});
  if (!layout) {
    std::fprintf(stderr, "fabmark bench soak: %s\n", layout.status().c_str());
    return 1;
  }
  scene->trajectory.amplitude_mm = Eigen::Vector3d(30, 15, 25);
  scene->trajectory.spin_rad_per_s = 0.25;
  scene->trajectory.wobble_rad = 0.12;
  sim::VirtualRig world(rig, render::SceneObject(scene->mesh, *layout, markers::Appearance::naive));
  std::vector<std::vector<std::byte>> left_frames, right_frames;
  cv::Mat l, r;
  for (long long k = 0; k < *rendered; ++k) {
    world.set_exposure(scene->trajectory, static_cast<double>(k) / *rate);
    world.render_ir_pair(true, static_cast<std::uint64_t>(k), l, r);
    left_frames.emplace_back(reinterpret_cast<const std::byte*>(l.data),
                             reinterpret_cast<const std::byte*>(l.data) + l.total());
    right_frames.emplace_back(reinterpret_cast<const std::byte*>(r.data),
                              reinterpret_cast<const std::byte*>(r.data) + r.total());
    if (!json) std::fprintf(stderr, "\rrendering the replay set: %lld/%lld IR pairs", k + 1, *rendered);
  }
  if (!json) std::fprintf(stderr, "\n");

  const hal::CameraMode mode{rig.ir.left.width, rig.ir.left.height, hal::PixelFormat::grey, 1.0 / *rate};
  hal::FakeCamera left(mode, std::move(left_frames), 4, true), right(mode, std::move(right_frames), 4, false);
  hal::FakeStrobe strobe;
  hal::FakeProjector projector({rig.projector.width, rig.projector.height, *rate}, 2, true);
  pipeline::RegistrationStage tracker(rig.ir, *layout);
  pipeline::CrosshairStage crosshairs(rig.projector, rig.rgb_from_left, *layout);
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = *rate;
  config.prediction.centre_model = layout->centroid();
  pipeline::Appliance app(hal::Rig{&left, &right, nullptr, &strobe, &projector}, tracker, crosshairs, config);
  // Cameras read out 1 ms before each vblank, as in bench loop.
  const MonoNs epoch = monotonic_now_ns() + 50'000'000;
  projector.set_epoch(epoch);
  left.set_epoch(epoch - 1'000'000);

  std::atomic<bool> stop{false};
  const auto frames = static_cast<std::uint64_t>(*minutes * 60 * *rate);
  Status result = Status::ok();  // the loop thread's until `finished`
  std::atomic<bool> finished{false};
  std::thread loop([&] {
    result = app.run(stop, frames);
    finished = true;
  });

  // This thread only samples and prints; what it allocates is not the frame path's.
  const AllocationCounter::Exempt sampler;
  const auto interval_ns = static_cast<MonoNs>(*interval * 1e9);
  // The first interval starts after a second of warm-up: the loop's first frames
  // size its buffers (start-up, not steady state).
  MonoNs next = monotonic_now_ns() + 1'000'000'000;
  sleep_until_ns(next);
  Sample last = sample(app);
  auto first_rss = resident_mib();
  if (!first_rss) {
    stop = true;
    loop.join();
    std::fprintf(stderr, "fabmark bench soak: %s\n", first_rss.status().c_str());
    return 1;
  }
  if (!json)
    std::printf("fabmark bench soak: %.0f Hz, %.1f min, tracking + cross-hairs, resident %.1f MiB after warm-up\n",
                *rate, *minutes, *first_rss);
  AllocationCounter::start();
  double max_rss_change = 0;
  std::uint64_t allocations_total = 0, misses_total = 0;
  int index = 0;
  if (json) std::printf("{\"rate_hz\": %.1f, \"interval_s\": %.1f, \"intervals\": [", *rate, *interval);
  while (!finished.load()) {
    next += interval_ns;
    sleep_until_ns(next);
    const std::uint64_t allocations = AllocationCounter::stop();
    AllocationCounter::start();
    const Sample now = sample(app);
    auto rss = resident_mib();
    if (!rss) {
      std::fprintf(stderr, "fabmark bench soak: %s\n", rss.status().c_str());
      break;
    }
    const std::uint64_t presented = now.frames - last.frames;
    const double tracked = presented > 0 ? static_cast<double>(now.tracked - last.tracked) / presented : 0;
    max_rss_change = std::max(max_rss_change, std::abs(*rss - *first_rss));
    allocations_total += allocations;
    misses_total += now.misses - last.misses;
    ++index;
    if (json) {
      std::printf(
          "%s{\"interval\": %d, \"resident_mib\": %.2f, \"allocations\": %llu, \"deadline_misses\": %llu, "
          "\"frames\": %llu, \"tracked_fraction\": %.4f}",
          index > 1 ? ", " : "", index, *rss, static_cast<unsigned long long>(allocations),
          static_cast<unsigned long long>(now.misses - last.misses), static_cast<unsigned long long>(presented),
          tracked);
    } else {
      std::printf(
          "  %4d  resident %8.2f MiB  allocations %6llu  deadline misses %5llu  frames %7llu  tracked %5.1f %%\n",
          index, *rss, static_cast<unsigned long long>(allocations),
          static_cast<unsigned long long>(now.misses - last.misses), static_cast<unsigned long long>(presented),
          100 * tracked);
    }
    std::fflush(stdout);
    last = now;
  }
  (void)AllocationCounter::stop();
  stop = true;
  loop.join();
  if (!result) {
    std::fprintf(stderr, "fabmark bench soak: %s\n", result.c_str());
    return 1;
  }
  if (json) {
    std::printf(
        "], \"resident_change_max_mib\": %.2f, \"allocations\": %llu, \"deadline_misses\": %llu, \"frames\": %llu}\n",
        max_rss_change, static_cast<unsigned long long>(allocations_total),
        static_cast<unsigned long long>(misses_total), static_cast<unsigned long long>(app.progress()));
  } else {
    std::printf(
        "  resident memory moved at most %.2f MiB from the first interval; %llu allocations, %llu deadline "
        "misses in %llu frames\n",
        max_rss_change, static_cast<unsigned long long>(allocations_total),
        static_cast<unsigned long long>(misses_total), static_cast<unsigned long long>(app.progress()));
  }
  return 0;
}

}  // namespace fabmark::cli
