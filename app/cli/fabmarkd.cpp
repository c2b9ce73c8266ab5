// SPDX-License-Identifier: MIT
// `fabmarkd --config FILE`: the boot-to-projection daemon. Runs the appliance on
// the rig its config names, until SIGTERM/SIGINT (exit 0 after finishing the
// frame, CRTC restored) or until a device cannot be opened or is lost (exit 69,
// so systemd restarts the unit). Speaks systemd's notify protocol: READY=1 once the loop
// runs, WATCHDOG=1 at half the watchdog interval only while the loop presents
// frames (a stalled loop lets the watchdog fire), STATUS= with the frame rate and
// the tracking state ("no IR pairs" when the cameras deliver none; stderr says why,
// camera_flow_log.hpp). Exit 78: the config or a file it names is wrong; 64: the
// command line is (neither restarts; app/cli/daemon_exit.hpp).
//
// Config (YAML; every key is checked, unknown keys are refused): the keys, their
// types, ranges and defaults are the schema in daemon_config_schema.cpp, which the
// README's table "fabmarkd's config file" is generated from.
#include <unistd.h>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <thread>

#include "app/cli/args.hpp"
#include "app/cli/camera_flow_log.hpp"
#include "app/cli/daemon_config.hpp"
#include "app/cli/daemon_exit.hpp"
#include "app/cli/hardware_appliance.hpp"
#include "app/cli/rig_calibration_run.hpp"
#include "app/cli/scanout_copy.hpp"
#include "app/control/appliance_control.hpp"
#include "app/control/control_server.hpp"
#include "app/control/control_token.hpp"
#include "app/eval/virtual_appliance.hpp"
#include "platform/clock.hpp"
#include "platform/sd_notify.hpp"

namespace {

using namespace fabmark;

std::atomic<bool>* stop_flag() {
  static std::atomic<bool> flag{false};  // reachable from the signal handler
  return &flag;
}
extern "C" void on_signal(int) { stop_flag()->store(true); }

// Either assembly, behind the loop they share.
struct Assembled {
  std::unique_ptr<eval::VirtualAppliance> virtual_rig;
  std::unique_ptr<cli::HardwareAppliance> hardware_rig;
  pipeline::Appliance* appliance = nullptr;
  std::string description;
};

// The real devices, noting a failure to open them in `context` (a bool): the one
// start-up failure a restart may cure.
Result<std::unique_ptr<cli::HardwareRig>> open_devices(const rig::RigDevices& d, const std::string& file,
                                                       const cli::HardwareRigNeeds& needs, void* context) {
  auto rig = cli::HardwareRig::open_real(d, file, needs);
  if (!rig) *static_cast<bool*>(context) = true;
  return rig;
}

// `devices_failed` says whether a failure came from opening the devices (else it
// is the config's or a file's it names).
Result<Assembled> assemble(const cli::DaemonConfig& c, bool& devices_failed) {
  // A CPU the machine lacks is the config's mistake (a board profile on another
  // board), refused before any work rather than logged once as a refused affinity.
  const long cpus = sysconf(_SC_NPROCESSORS_CONF);
  for (auto [key, cpu] : {std::pair{"capture_cpu", c.capture_cpu}, std::pair{"process_cpu", c.process_cpu}})
    if (cpu >= 0 && cpus > 0 && cpu >= cpus)
      return Status::error(ErrorCode::invalid_argument, "%s: %d, but this machine has CPUs 0 to %ld", key, cpu,
                           cpus - 1);
  rig::RigFile file;
  std::string name;
  if (c.rig == "virtual" && !c.scanout_copy.empty())
    return Status::error(ErrorCode::invalid_argument,
                         "scanout_copy: the copy is read back from a DRM projector's writeback connector; the "
                         "built-in virtual rig has none (give a rig file with a devices: section)");
  if (c.rig == "virtual") {
    // The built-in virtual rig as calibration on the rig measured it (once, cached),
    // never the world's truth; a stop request ends the calibration too.
    const std::string cache = c.calibration_dir.empty() ? cli::default_cache_dir() : c.calibration_dir;
    auto path = cli::cached_virtual_calibration(rig::VirtualWorld::paper_default(), cache, true, stop_flag());
    if (!path) return path.status();
    auto read = rig::read_rig_file(*path);
    if (!read) return read.status();
    file = std::move(*read);
    name = *path;
  } else {
    auto read = rig::read_rig_file(c.rig);
    if (!read) return read.status();
    file = std::move(*read);
    name = c.rig;
  }
  pipeline::ApplianceConfig config;
  config.hold_pose_s = c.hold_pose_s;
  config.capture_rt.cpu = c.capture_cpu;
  config.capture_rt.priority = c.capture_priority;
  config.process_rt.cpu = c.process_cpu;
  config.process_rt.priority = c.process_priority;
  Assembled a;
  if (file.devices) {
    cli::HardwareApplianceOptions o;
    o.rig = std::move(file);
    o.rig_name = name;
    o.layout_path = c.layout;
    o.further_layout_paths = c.further_layouts;
    o.compensation = c.compensation;
    o.appearance = c.appearance;
    o.texture = c.texture;
    o.textures = c.textures;
    o.rate_hz = c.rate_hz;
    o.scanout_copy = !c.scanout_copy.empty();
    auto h = cli::HardwareAppliance::create(o, config, open_devices, &devices_failed);
    if (!h) return h.status();
    a.description = "devices of " + name + ":\n" + (*h)->devices().summary();
    a.hardware_rig = std::move(*h);
    a.appliance = &a.hardware_rig->appliance();
    return a;
  }
  if (!c.scanout_copy.empty())
    return Status::error(ErrorCode::invalid_argument,
                         "scanout_copy: the copy is read back from a DRM projector's writeback connector; the rig "
                         "'%s' has no devices: section (a virtual rig)",
                         name.c_str());
  eval::VirtualApplianceOptions o;
  o.rig = std::move(file);
  o.rig_name = name;
  o.seconds = 0;
  o.object = c.object;
  o.layout_path = c.layout;
  o.further_layouts = c.further_layouts;
  o.appearance = c.appearance;
  o.seed = static_cast<std::uint64_t>(c.seed);
  o.compensation = c.compensation;
  o.texture = c.texture;
  o.textures = c.textures;
  o.rate_hz = c.rate_hz;
  config.frame_rate_hz = c.rate_hz > 0 ? c.rate_hz : rig::virtual_world(o.rig).frame_rate_hz;
  auto v = eval::VirtualAppliance::create(o, config);
  if (!v) return v.status();
  a.description = "virtual rig (" + name + "), " + c.object;
  a.virtual_rig = std::move(*v);
  a.appliance = &a.virtual_rig->appliance();
  return a;
}

// The control page over the assembled loop: its thumbnails, its look, a token
// when it listens beyond loopback (made at first start and printed that once).
Result<std::unique_ptr<control::ControlServer>> serve_control_page(const cli::DaemonConfig& c, Assembled& a,
                                                                   pipeline::LiveView& live,
                                                                   std::unique_ptr<control::ApplianceControl>& target,
                                                                   std::unique_ptr<control::ControlApi>& api) {
  const std::string cache = c.calibration_dir.empty() ? cli::default_cache_dir() : c.calibration_dir;
  control::ControlApiOptions options;
  std::string token_note;
  if (!control::is_loopback(c.control_address)) {
    const std::string file = c.control_token_file.empty() ? cache + "/control-token" : c.control_token_file;
    bool created = false;
    auto token = control::load_or_create_token(file, created);
    if (!token) {
      Status s = token.status();
      return s.prefix("control_token_file: ");
    }
    options.token = *token;
    token_note = created ? "; its token (written to " + file + ", mode 0600; shown this once): " + *token
                         : "; its token is in " + file;
  }
  a.appliance->set_live_view(&live);
  control::ApplianceControlParts parts;
  parts.appliance = a.appliance;
  parts.stage = a.virtual_rig ? a.virtual_rig->compensation() : a.hardware_rig->compensation();
  parts.textures = c.textures;
  parts.live = &live;
  parts.texture = c.texture;
  parts.appearance = markers::to_string(c.appearance);
  parts.rig = a.description.substr(0, a.description.find('\n'));
  parts.texture_folder = c.texture_folder.empty() ? cache + "/textures" : c.texture_folder;
  target = std::make_unique<control::ApplianceControl>(std::move(parts));
  api = std::make_unique<control::ControlApi>(*target, options);
  control::ControlServerOptions o;
  o.address = c.control_address;
  o.port = c.control_port;
  auto server = control::ControlServer::start(*api, o);
  if (!server) return server.status();
  std::fprintf(stderr, "fabmarkd: control page on %s%s\n", (*server)->url().c_str(), token_note.c_str());
  return server;
}

}  // namespace

int main(int argc, char** argv) {
  // First: a SIGTERM during start-up (systemd stopping a unit that is still
  // starting) must end in a clean exit 0, not death by the signal.
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  auto args = cli::Args::parse(argc, argv, 1, {});
  if (!args || !args->has("config") || !args->positional().empty() || !args->reject_unknown({"config"})) {
    if (!args) std::fprintf(stderr, "fabmarkd: %s\n", args.status().c_str());
    std::fprintf(stderr, "usage: fabmarkd --config FILE\n");
    return cli::kExitUsage;
  }
  auto config = cli::read_config(args->get("config", ""));
  if (!config) {
    std::fprintf(stderr, "fabmarkd: %s\n", config.status().c_str());
    return cli::kExitBadConfig;
  }
  // Pictures uploaded on the control page need a library the stage holds from the start.
  if (config->control_page && !config->textures) config->textures = std::make_shared<compensation::TextureLibrary>();
  auto notifier = SdNotifier::from_environment();
  if (!notifier) {
    std::fprintf(stderr, "fabmarkd: %s\n", notifier.status().c_str());
    return cli::kExitBadConfig;  // NOTIFY_SOCKET is the unit's configuration
  }
  bool devices_failed = false;
  auto built = assemble(*config, devices_failed);
  if (!built && stop_flag()->load()) return cli::kExitStopped;  // stopped while calibrating or starting
  if (!built) {
    std::fprintf(stderr, "fabmarkd: %s\n", built.status().c_str());
    return devices_failed ? cli::kExitDeviceLost : cli::kExitBadConfig;
  }
  if (stop_flag()->load()) return cli::kExitStopped;  // stopped while starting: nothing was shown yet
  std::fprintf(stderr, "fabmarkd: %s\n", built->description.c_str());
  // Its first copy comes a period after the loop starts presenting.
  std::unique_ptr<cli::ScanoutCopier> copier;
  if (!config->scanout_copy.empty() && built->hardware_rig) {
    auto started = cli::ScanoutCopier::start(*built->hardware_rig->devices().projector(), config->scanout_copy,
                                             config->scanout_copy_period_s);
    if (!started) {
      std::fprintf(stderr, "fabmarkd: %s\n", started.status().c_str());
      return cli::kExitBadConfig;
    }
    copier = std::move(*started);
  }
  pipeline::Appliance& appliance = *built->appliance;
  pipeline::LiveView live_view;
  std::unique_ptr<control::ApplianceControl> control_target;
  std::unique_ptr<control::ControlApi> control_api;
  std::unique_ptr<control::ControlServer> control_server;
  if (config->control_page) {
    auto served = serve_control_page(*config, *built, live_view, control_target, control_api);
    if (!served) {
      std::fprintf(stderr, "fabmarkd: %s\n", served.status().c_str());
      return cli::kExitBadConfig;
    }
    control_server = std::move(*served);
  }
  Status result = Status::ok();
  std::atomic<bool> finished{false};
  std::thread loop([&] {
    result = appliance.run(*stop_flag());
    finished = true;
  });
  // READY once the first frame is on screen (or the loop already ended), so
  // `systemctl start` returns when the projector shows something.
  while (appliance.progress() == 0 && !finished.load() && !stop_flag()->load()) {
    const timespec ts{0, 5'000'000};
    nanosleep(&ts, nullptr);
  }
  (void)notifier->notify("READY=1\nSTATUS=projecting");

  const double ping = notifier->watchdog_s() > 0 ? notifier->watchdog_s() / 2 : 1.0;
  std::uint64_t last_frames = appliance.progress();
  // On the clock, not counted in sleeps: a sleep can overrun (an emulated or a
  // loaded machine), and the frame rate must not read high for it.
  MonoNs last_ping_ns = monotonic_now_ns();
  cli::CameraFlowLog camera_flow(cli::sample_camera_flow(appliance, last_ping_ns), stderr);
  bool realtime_logged = false;
  while (!finished.load()) {
    // 5 ms: the loop's end (a stop request) is seen at once, not a share of the
    // 100 ms that SIGTERM to exit may take.
    const timespec ts{0, 5'000'000};
    nanosleep(&ts, nullptr);
    // Once, when both loop threads have asked for their real-time settings: a
    // refusal (no CAP_SYS_NICE, a low RLIMIT_MEMLOCK) leaves the loop running
    // at normal priority, which the journal must say.
    char refused[400];
    if (!realtime_logged && appliance.realtime_refusals(refused, sizeof refused)) {
      realtime_logged = true;
      if (refused[0] != '\0') {
        std::fprintf(stderr, "fabmarkd: real-time settings refused, running without them: %s\n", refused);
      } else {
        std::fprintf(stderr, "fabmarkd: real-time settings applied (SCHED_FIFO, memory locked, CPUs as configured)\n");
      }
    }
    const MonoNs now_ns = monotonic_now_ns();
    if (static_cast<double>(now_ns - last_ping_ns) >= ping * 1e9) {
      const double elapsed_s = static_cast<double>(now_ns - last_ping_ns) * 1e-9;
      last_ping_ns = now_ns;
      const std::uint64_t frames = appliance.progress();
      pipeline::PoseSample pose;
      // "tracking": a pose from IR frames exposed within the last ping interval
      // (the mailbox keeps the last pose found, however old).
      const bool fresh = appliance.latest_pose(pose) && now_ns - pose.exposure_ns < static_cast<MonoNs>(ping * 1e9);
      const bool pairs_flow = camera_flow.update(cli::sample_camera_flow(appliance, now_ns));
      char state[48] = "searching";
      if (!pairs_flow)
        std::snprintf(state, sizeof state, "no IR pairs");
      else if (fresh && pose.state == pipeline::TrackState::tracking)
        std::snprintf(state, sizeof state, "tracking on %d markers", pose.markers);
      else if (fresh)
        std::snprintf(state, sizeof state, "holding the last pose");
      char status[128];
      // The watchdog is fed only while the loop presents frames: a stalled loop
      // (a hung driver call, a stopped process) lets systemd restart us.
      std::snprintf(status, sizeof status, "%sSTATUS=%.1f fps, %s", frames > last_frames ? "WATCHDOG=1\n" : "",
                    static_cast<double>(frames - last_frames) / elapsed_s, state);
      (void)notifier->notify(status);  // a failed notification must not stop the projection
      last_frames = frames;
    }
  }
  loop.join();
  control_server.reset();  // before the loop it reads
  copier.reset();          // before the projector it copies from
  (void)notifier->notify("STOPPING=1");
  if (!result) {
    std::fprintf(stderr, "fabmarkd: %s\n", result.c_str());
    return cli::kExitDeviceLost;
  }
  return cli::kExitStopped;
}
