// SPDX-License-Identifier: MIT
// `fabmarkd --config FILE`: the boot-to-projection daemon. Runs the appliance until
// SIGTERM/SIGINT (exit 0 after finishing the frame) or until the projector is lost
// (exit 1, so the supervisor restarts it). Speaks systemd's notify protocol:
// READY=1 once the loop runs, WATCHDOG=1 at half the watchdog interval while
// frames are being presented, STATUS= with the frame rate and tracking state.
//
// Config (YAML, cv::FileStorage):
//   rig: virtual            the virtual rig (the only rig fabmarkd drives so far)
//   rig_file: PATH          optional rig description for the virtual rig
//   object: cone | bunny | PATH.ply
//   appearance: naive | smoothing | covering
//   rate_hz: 60
//   seed: 1
//   compensation: 0 | 1     closed-loop compensation (1) or cross-hairs on the markers (0)
//   calibration_dir: PATH   where the compensation's calibration files are written
#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <opencv2/core.hpp>
#include <string>
#include <thread>

#include "app/cli/args.hpp"
#include "app/cli/virtual_appliance.hpp"
#include "app/sim/yaml_file.hpp"
#include "platform/atomic_file.hpp"
#include "platform/sd_notify.hpp"

namespace {

using namespace fabmark;

std::atomic<bool>* stop_flag() {
  static std::atomic<bool> flag{false};  // reachable from the signal handler
  return &flag;
}
extern "C" void on_signal(int) { stop_flag()->store(true); }

Result<cli::VirtualApplianceOptions> read_config(const std::string& path) {
  cv::FileStorage fs;
  FABMARK_TRY(sim::open_yaml(path, 1 << 20, fs));
  cli::VirtualApplianceOptions o;
  o.seconds = 0;
  const cv::FileNode rig = fs["rig"];
  if (!rig.empty() && (!rig.isString() || static_cast<std::string>(rig) != "virtual")) {
    return Status::error(ErrorCode::unsupported, "%s: key 'rig': only 'virtual' is supported by fabmarkd",
                         path.c_str());
  }
  if (!fs["rig_file"].empty()) {
    auto r = sim::read_rig(static_cast<std::string>(fs["rig_file"]));
    if (!r) return r.status();
    o.rig = *r;
  }
  if (!fs["object"].empty()) o.object = static_cast<std::string>(fs["object"]);
  if (!fs["appearance"].empty() &&
      !markers::parse_appearance(static_cast<std::string>(fs["appearance"]), o.appearance)) {
    return Status::error(ErrorCode::parse_error, "%s: key 'appearance': expected naive, smoothing or covering",
                         path.c_str());
  }
  if (!fs["rate_hz"].empty()) {
    const double r = static_cast<double>(fs["rate_hz"]);
    if (!(r >= 1 && r <= 1000))
      return Status::error(ErrorCode::out_of_range, "%s: key 'rate_hz': expected 1 to 1000", path.c_str());
    o.rig.frame_rate_hz = r;
  }
  if (!fs["compensation"].empty()) o.compensation = static_cast<int>(fs["compensation"]) != 0;
  if (!fs["calibration_dir"].empty()) o.calibration_dir = static_cast<std::string>(fs["calibration_dir"]);
  if (!fs["seed"].empty()) o.seed = static_cast<std::uint64_t>(static_cast<int>(fs["seed"]));
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  auto args = cli::Args::parse(argc, argv, 1, {});
  if (!args || !args->has("config")) {
    std::fprintf(stderr, "usage: fabmarkd --config FILE\n");
    return 2;
  }
  auto options = read_config(args->get("config", ""));
  if (!options) {
    std::fprintf(stderr, "fabmarkd: %s\n", options.status().c_str());
    return 2;
  }
  auto notifier = SdNotifier::from_environment();
  if (!notifier) {
    std::fprintf(stderr, "fabmarkd: %s\n", notifier.status().c_str());
    return 2;
  }
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = options->rig.frame_rate_hz;
  auto built = cli::VirtualAppliance::create(*options, config);
  if (!built) {
    std::fprintf(stderr, "fabmarkd: %s\n", built.status().c_str());
    return 1;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  cli::VirtualAppliance& v = **built;
  Status result = Status::ok();
  std::atomic<bool> finished{false};
  std::thread loop([&] {
    result = v.appliance().run(*stop_flag());
    finished = true;
  });
  (void)notifier->notify("READY=1\nSTATUS=projecting");
  const double ping = notifier->watchdog_s() > 0 ? notifier->watchdog_s() / 2 : 1.0;
  std::uint64_t last_frames = 0;
  double since_ping = 0;
  while (!finished.load()) {
    const timespec ts{0, 50'000'000};  // 50 ms: the stop request is seen well within 100 ms
    nanosleep(&ts, nullptr);
    since_ping += 0.05;
    if (since_ping >= ping) {
      since_ping = 0;
      const auto frames = static_cast<std::uint64_t>(v.sim().projector().flips());
      pipeline::PoseSample pose;
      const bool tracking = v.appliance().latest_pose(pose);
      char status[128];
      std::snprintf(status, sizeof status, "%sSTATUS=%.1f fps, %s", frames > last_frames ? "WATCHDOG=1\n" : "",
                    static_cast<double>(frames - last_frames) / ping, tracking ? "tracking" : "searching");
      (void)notifier->notify(status);  // a failed notification must not stop the projection
      last_frames = frames;
    }
  }
  loop.join();
  (void)notifier->notify("STOPPING=1");
  if (!result) {
    std::fprintf(stderr, "fabmarkd: %s\n", result.c_str());
    return 1;
  }
  return 0;
}
