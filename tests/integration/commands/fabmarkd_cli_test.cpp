// SPDX-License-Identifier: MIT
// fabmarkd as systemd runs it: config errors (exit 78 with the key), a hardware
// rig whose devices are absent (exit 69 naming the device), the virtual rig
// started with a notify socket (READY=1, then WATCHDOG=1 while frames are
// presented), SIGTERM after READY and during start-up (exit 0 both times).
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "app/cli/daemon_exit.hpp"
#include "platform/atomic_file.hpp"
#include "tests/integration/command_run.hpp"
#include "tests/integration/daemon_process.hpp"

namespace fabmark {
namespace {

using testing::ScratchDir;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// `deadline_s` > 0: killed after that long (timeout(1) exits 124), so a daemon
// that blocks fails its test instead of hanging it.
testing::CommandRun run_daemon(const std::string& args, int deadline_s = 0) {
  testing::CommandRun r;
  const std::string limit = deadline_s > 0 ? "timeout -k 2 " + std::to_string(deadline_s) + " " : "";
  const std::string command = limit + std::string(FABMARKD_BIN) + " " + args + " 2>&1";
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) r.out.append(buffer, n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(FabmarkdCli, ConfigErrorsNameTheKeyAndExitWithTheBadConfigCode) {
  ScratchDir tmp("fabmarkd_cfg_");
  struct Case {
    std::string config;
    std::string expect;
  };
  const Case cases[] = {
      {"rig: virtual\nrate_hzz: 5\n", "rate_hzz: unknown key; did you mean 'rate_hz'?"},
      {"seed: abc\n", "seed: expected an integer"},
      {"compensation: maybe\n", "compensation: expected 0 or 1"},
      {"rate_hz: 0\n", "rate_hz: 0 is outside 1 to 1000"},
      {"appearance: glossy\n", "appearance: 'glossy'"},
      {"texture: zebra\n", "texture 'zebra': expected one of rainbow, brick, giraffe, cheetah, checker, uniform"},
      {"specular: 3\n", "specular: 3 is outside 0 to 1"},
      {"texture: /nonexistent/photo.png\n", "/nonexistent/photo.png: open failed"},
      {"texture: /nonexistent/model.mtl\n", "/nonexistent/model.mtl: open failed"},
      {"viewer: [1, 2]\n", "viewer: expected a 1x3 matrix"},
      {"", "the file is empty"},
      {"rig: [unclosed\n", "YAML syntax error"},
      // A board profile's CPUs on a machine with fewer (no real machine here has 1024).
      {"capture_cpu: 1023\n", "capture_cpu: 1023, but this machine has CPUs 0 to "},
      {"process_cpu: 1023\n", "process_cpu: 1023, but this machine has CPUs 0 to "},
      {"capture_priority: 100\n", "capture_priority: 100 is outside 0 to 99"},
      {"further_layouts: /nonexistent/second.yaml\n", "/nonexistent/second.yaml: open failed"},
  };
  for (const auto& c : cases) {
    write(tmp.path("d.yaml"), c.config);
    const auto r = run_daemon("--config " + tmp.path("d.yaml"));
    EXPECT_EQ(r.status, 78) << c.config << r.out;
    EXPECT_TRUE(has(r.out, c.expect)) << c.config << " -> " << r.out;
  }
  EXPECT_EQ(run_daemon("").status, 64);
  EXPECT_EQ(run_daemon("--config " + tmp.path("missing.yaml")).status, 78);
  EXPECT_EQ(run_daemon("--config " + tmp.path("d.yaml") + " --verbose").status, 64);
  EXPECT_EQ(run_daemon("--config " + tmp.path("d.yaml") + " --config " + tmp.path("d.yaml")).status, 64);
}

TEST(FabmarkdCli, AFifoAsConfigOrRigFileIsRefusedWithoutBlocking) {
  ScratchDir tmp("fabmarkd_fifo_");
  const std::string fifo = tmp.path("fifo.yaml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto r = run_daemon("--config " + fifo, 20);
  EXPECT_EQ(r.status, 78) << r.out;
  EXPECT_TRUE(has(r.out, "fabmarkd: " + fifo + ": is a FIFO; fabmark reads only regular files")) << r.out;
  write(tmp.path("d.yaml"), "rig: " + fifo + "\n");
  r = run_daemon("--config " + tmp.path("d.yaml"), 20);
  EXPECT_EQ(r.status, 78) << r.out;
  EXPECT_TRUE(has(r.out, fifo + ": is a FIFO; fabmark reads only regular files")) << r.out;
}

// The unit must keep from restarting exactly the codes a restart cannot cure.
TEST(FabmarkdCli, TheUnitPreventsRestartsOnTheConfigAndUsageCodes) {
  auto unit = read_file(FABMARK_TEST_DATA "/../../toolchain/fabmarkd.service");
  ASSERT_TRUE(unit.is_ok()) << unit.status().c_str();
  const std::string line = "\nRestartPreventExitStatus=" + std::to_string(cli::kExitUsage) + " " +
                           std::to_string(cli::kExitBadConfig) + "\n";
  EXPECT_TRUE(has(*unit, line)) << *unit;
  EXPECT_TRUE(has(*unit, "\nRestart=on-failure\n")) << *unit;  // and the device code is restarted
  EXPECT_EQ(cli::kExitDeviceLost, 69);
  EXPECT_EQ(cli::kExitBadConfig, 78);
  EXPECT_EQ(cli::kExitUsage, 64);
}

TEST(FabmarkdCli, ScanoutCopyIsRefusedWithoutADrmProjector) {
  ScratchDir tmp("fabmarkd_scanout_");
  write(tmp.path("d.yaml"), "rig: virtual\nscanout_copy: " + tmp.path("s.ppm") + "\n");
  const auto r = run_daemon("--config " + tmp.path("d.yaml"));
  EXPECT_EQ(r.status, 78) << r.out;
  EXPECT_TRUE(has(r.out, "scanout_copy: the copy is read back from a DRM projector's writeback connector")) << r.out;
  write(tmp.path("p.yaml"), "scanout_copy_period_s: 0\n");
  const auto p = run_daemon("--config " + tmp.path("p.yaml"));
  EXPECT_EQ(p.status, 78) << p.out;
  EXPECT_TRUE(has(p.out, "scanout_copy_period_s: 0 is outside 0.05 to 3600")) << p.out;
}

TEST(FabmarkdCli, HardwareRigWithAbsentDevicesExitsWithTheDeviceCodeNamingTheDevice) {
  ScratchDir tmp("fabmarkd_hw_");
  write(tmp.path("rig.yaml"),
        "fabmark_rig_version: 2\n"
        "ir_left: { image_size: [640, 480], camera_matrix: [600, 0, 319.5, 0, 600, 239.5, 0, 0, 1],\n"
        "  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [0, 0, 0] }\n"
        "ir_right: { image_size: [640, 480], camera_matrix: [600, 0, 319.5, 0, 600, 239.5, 0, 0, 1],\n"
        "  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [-120, 0, 0],\n"
        "  pose_calibrated: 1 }\n"
        "projector: { model: pinhole, image_size: [1024, 768], camera_matrix: [1500, 0, 511.5, 0, 1500, 383.5, 0, 0, "
        "1],\n  distortion_coefficients: [0, 0, 0, 0, 0], R: [1, 0, 0, 0, 1, 0, 0, 0, 1], T: [60, -80, 0] }\n"
        "devices:\n"
        "  ir_left: { card: 'no such camera', bus_info: 'platform:nowhere', width: 640, height: 480 }\n"
        "  ir_right: { path: /dev/video99, width: 640, height: 480 }\n"
        "  strobe: { chip: gpiochip0, line: IR }\n"
        "  projector: { card: /dev/dri/card9 }\n");
  write(tmp.path("layout.yaml"), "");
  // The layout is read before the devices are opened: give a real one.
  ASSERT_EQ(testing::run_fabmark("layout spread --object cone --markers 8 -o " + tmp.path("layout.yaml")).status, 0);
  write(tmp.path("d.yaml"), "rig: " + tmp.path("rig.yaml") + "\nlayout: " + tmp.path("layout.yaml") + "\n");
  const auto r = run_daemon("--config " + tmp.path("d.yaml"));
  EXPECT_EQ(r.status, 69) << r.out;
  EXPECT_TRUE(has(r.out, "devices/ir_left: no V4L2 capture node with card 'no such camera'")) << r.out;
  // Compensation on devices needs what calibrate rig measures: without it the daemon
  // says so and what to run, before any device is opened.
  write(tmp.path("d.yaml"),
        "rig: " + tmp.path("rig.yaml") + "\nlayout: " + tmp.path("layout.yaml") + "\ncompensation: 1\n");
  const auto c = run_daemon("--config " + tmp.path("d.yaml"));
  EXPECT_EQ(c.status, 78) << c.out;  // the rig file lacks what compensation needs: a restart cannot help
  EXPECT_TRUE(has(c.out, "no measured pixel map and colour mixing")) << c.out;
  EXPECT_TRUE(has(c.out, "run fabmark calibrate rig --rig " + tmp.path("rig.yaml"))) << c.out;
  EXPECT_FALSE(has(c.out, "devices/ir_left")) << c.out;
}

// A datagram socket standing in for systemd's NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    ::unlink(path.c_str());
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] bool bound() const { return bound_; }
  // Everything received until `want` appears in one message or `timeout_ms` passes.
  std::string wait_for(const std::string& want, int timeout_ms) {
    std::string all;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[512];
      const ssize_t n = ::recv(fd_, buf, sizeof buf - 1, 0);
      if (n <= 0) continue;
      buf[n] = '\0';
      all += std::string(buf) + "|";
      if (has(buf, want)) break;
    }
    return all;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

// As systemd starts the unit: a notify socket and a watchdog pinged every 0.5 s.
testing::DaemonOptions under_systemd(const std::string& socket) {
  return {false, {{"NOTIFY_SOCKET", socket}, {"WATCHDOG_USEC", "1000000"}}};
}

TEST(FabmarkdCli, VirtualRigNotifiesReadyFeedsTheWatchdogAndStopsCleanlyOnSigterm) {
  ScratchDir tmp("fabmarkd_run_");
  write(tmp.path("d.yaml"), "rig: virtual\nrate_hz: 20\n");
  NotifySocket sock(tmp.path("notify.sock"));
  ASSERT_TRUE(sock.bound());
  testing::DaemonProcess daemon(tmp.path("d.yaml"), tmp.path("log.txt"), under_systemd(tmp.path("notify.sock")));
  ASSERT_TRUE(daemon.started());
  const std::string ready = sock.wait_for("READY=1", 60'000);
  ASSERT_TRUE(has(ready, "READY=1")) << ready;
  // The watchdog is fed only while the loop presents frames.
  const std::string pings = sock.wait_for("WATCHDOG=1", 5'000);
  EXPECT_TRUE(has(pings, "WATCHDOG=1")) << pings;
  EXPECT_TRUE(has(pings, "fps")) << pings;
  ASSERT_TRUE(daemon.signal(SIGTERM));
  double seconds = 0;
  EXPECT_EQ(daemon.wait_exit(10, &seconds), 0);
  std::printf("fabmarkd: SIGTERM to exit %.0f ms\n", seconds * 1e3);  // the 100 ms, reported, not asserted
  EXPECT_TRUE(has(sock.wait_for("STOPPING=1", 1'000), "STOPPING=1"));
  // The journal says what became of the loop's real-time settings: granted as
  // root (CI), refused without CAP_SYS_NICE; either way one line, after READY.
  const std::string log = daemon.log();
  EXPECT_TRUE(has(log, "fabmarkd: real-time settings applied") ||
              has(log, "fabmarkd: real-time settings refused, running without them: "))
      << log;
}

TEST(FabmarkdCli, SigtermDuringStartUpIsACleanExit) {
  ScratchDir tmp("fabmarkd_early_");
  write(tmp.path("d.yaml"), "rig: virtual\nrate_hz: 20\n");
  NotifySocket sock(tmp.path("notify.sock"));
  ASSERT_TRUE(sock.bound());
  testing::DaemonProcess daemon(tmp.path("d.yaml"), tmp.path("log.txt"), under_systemd(tmp.path("notify.sock")));
  ASSERT_TRUE(daemon.started());
  // 0.4 s: past exec and the dynamic loader, inside start-up (assembling the
  // virtual rig takes over a second: the layout is spread, the world built).
  ::usleep(400'000);
  ASSERT_TRUE(daemon.signal(SIGTERM));
  EXPECT_EQ(daemon.wait_exit(10), 0);
  // The signal arrived before READY (else this test would prove nothing).
  EXPECT_FALSE(has(sock.wait_for("READY=1", 200), "READY=1"));
}

}  // namespace
}  // namespace fabmark
