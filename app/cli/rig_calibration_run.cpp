// SPDX-License-Identifier: MIT
#include "app/cli/rig_calibration_run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "app/calibration/projector_calibration.hpp"
#include "app/compensation/calibration_files.hpp"
#include "app/sim/calibration_rig.hpp"

namespace fabmark::cli {
namespace {

// Bump when the procedure changes what it measures: cached virtual calibrations
// made by an older procedure are then redone.
constexpr int kProcedureVersion = 3;

class TerminalOperator : public pipeline::CalibrationOperator {
 public:
  TerminalOperator(bool progress, const std::atomic<bool>* stop)
      : progress_(progress), tty_(isatty(STDERR_FILENO) == 1), keys_(isatty(STDIN_FILENO) == 1), stop_(stop) {}
  [[nodiscard]] bool cancelled() const override { return stop_ != nullptr && stop_->load(); }
  void cue(pipeline::CalibrationCue cue, int, const std::string& instruction) override {
    if (!progress_) return;
    std::fprintf(stderr, "%s-> %s%s\n", shown_ ? "\n" : "", instruction.c_str(),
                 keys_ && cue == pipeline::CalibrationCue::show_board
                     ? " (press Enter when coverage_live.png shows enough; 4 views at least)"
                     : "");
    shown_ = false;
  }
  // Enter on the terminal (stdin in its usual line mode): whatever was typed is
  // read and dropped, so a later step does not take it for its own.
  [[nodiscard]] bool enough_views() override {
    if (!keys_ || said_enough_) return said_enough_;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    const int ready = ::poll(&p, 1, 0);
    if (ready < 0 && errno != EINTR) {
      keys_ = false;  // no terminal to read after all: the coverage targets decide
      return false;
    }
    if (ready <= 0 || (p.revents & (POLLIN | POLLHUP)) == 0) return false;
    char buffer[256];
    const ssize_t n = ::read(STDIN_FILENO, buffer, sizeof buffer);
    if (n <= 0) {
      keys_ = false;  // end of input or an error: stop polling it
      return false;
    }
    said_enough_ = std::memchr(buffer, '\n', static_cast<std::size_t>(n)) != nullptr;
    return said_enough_;
  }
  void status(const std::string& line) override {
    if (!progress_) return;
    const MonoNs now = monotonic_now_ns();
    // A terminal gets a live line; a log gets one line every two seconds.
    if (now - last_ < (tty_ ? 100'000'000 : 2'000'000'000)) return;
    last_ = now;
    if (tty_) {
      std::fprintf(stderr, "\r%-118.118s", line.c_str());
      shown_ = true;
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  }
  void end_line() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  bool progress_, tty_;
  bool keys_;  // stdin is a terminal: Enter says the views will do
  bool said_enough_ = false;
  const std::atomic<bool>* stop_;
  bool shown_ = false;
  MonoNs last_ = 0;
};

// On the virtual rig the cues also move the scripted person.
class VirtualPersonOperator final : public TerminalOperator {
 public:
  VirtualPersonOperator(sim::CalibrationRig& rig, bool progress, const std::atomic<bool>* stop)
      : TerminalOperator(progress, stop), rig_(rig) {}
  void cue(pipeline::CalibrationCue cue, int index, const std::string& instruction) override {
    TerminalOperator::cue(cue, index, instruction);
    sim::OperatorTask task = sim::OperatorTask::idle;
    switch (cue) {
      case pipeline::CalibrationCue::show_board: task = sim::OperatorTask::wave_board; break;
      case pipeline::CalibrationCue::hold_board: task = sim::OperatorTask::hold_board; break;
      case pipeline::CalibrationCue::board_on_surface: task = sim::OperatorTask::board_on_surface; break;
      case pipeline::CalibrationCue::clear_surface: task = sim::OperatorTask::clear_surface; break;
      case pipeline::CalibrationCue::finished: task = sim::OperatorTask::idle; break;
    }
    rig_.person().ask(task, index, rig_.now_s());
  }

 private:
  sim::CalibrationRig& rig_;
};

std::string stem_of(const std::string& path) {
  for (const char* ext : {".yaml", ".yml"}) {
    const std::size_t n = std::strlen(ext);
    if (path.size() > n && path.compare(path.size() - n, n, ext) == 0) return path.substr(0, path.size() - n);
  }
  return path;
}

std::string base_name(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

rig::CameraBlock block(const pipeline::CameraResult& c) {
  return rig::CameraBlock{c.camera, c.from_ir_left, c.rms_px, c.views, true};
}

}  // namespace

Result<RigCalibrationReport> calibrate_rig(const hal::Rig& rig, pipeline::CalibrationOperator& person,
                                           const RigCalibrationRun& run, const rig::RigFile& base,
                                           const std::string& out_path) {
  const MonoNs t0 = monotonic_now_ns();
  const auto& o = run.options;
  if (o.projector_poses < 3)
    return Status::error(ErrorCode::invalid_argument,
                         "--projector-poses %d: the projector's intrinsics need 3 board poses or more",
                         o.projector_poses);
  RigCalibrationReport report;
  rig::RigFile out;
  out.devices = base.devices;
  out.virtual_world = base.virtual_world;
  out.square_size = o.square_mm;

  auto cameras = pipeline::calibrate_cameras_on_rig(rig, person, o);
  if (!cameras) return cameras.status();
  report.cameras = *cameras;
  out.ir_left = block(cameras->ir_left);
  out.ir_right = block(cameras->ir_right);
  out.rgb = block(cameras->rgb);
  out.stereo_rms = cameras->stereo_rms_px;
  out.rgb_rms = cameras->rgb.rms_px;
  FABMARK_TRY(rig::write_rig_file(out_path, out));

  auto projector = pipeline::calibrate_projector_on_rig(rig, person, o, *cameras);
  if (!projector) return Status(projector.status()).prefix("(cameras saved in %s) ", out_path.c_str());
  report.projector = *projector;
  report.model = run.projector == ProjectorChoice::pinhole                      ? rig::ProjectorModel::pinhole
                 : run.projector == ProjectorChoice::coaxial                    ? rig::ProjectorModel::coaxial
                 : projector->optical_centre_offset_mm <= run.coaxial_within_mm ? rig::ProjectorModel::coaxial
                                                                                : rig::ProjectorModel::pinhole;
  rig::ProjectorBlock p;
  p.model = report.model;
  p.camera = projector->projector;
  if (p.model == rig::ProjectorModel::coaxial) p.camera.distortion = {};  // the coaxial block has no lens of its own
  p.from_ir_left = p.model == rig::ProjectorModel::coaxial ? cameras->rgb.from_ir_left : projector->from_ir_left;
  p.rms = projector->reprojection_px;
  out.projector = p;
  FABMARK_TRY(rig::write_rig_file(out_path, out));

  auto surface = pipeline::calibrate_surface_on_rig(rig, person, o, *cameras);
  if (!surface) return Status(surface.status()).prefix("(cameras and projector saved in %s) ", out_path.c_str());
  if (report.model == rig::ProjectorModel::coaxial) {
    // Coaxial: the dense map on the white surface fixes the projector's intrinsics
    // (and its rotation about the shared centre) better than the board poses did.
    auto coaxial = calibration::coaxial_projector(surface->map, cameras->rgb.camera);
    if (!coaxial) return Status(coaxial.status()).prefix("(cameras and projector saved in %s) ", out_path.c_str());
    report.coaxial_rms_px = coaxial->rms_px;
    const double turn = geometry::RigidTransform{coaxial->R_from_camera, {}}.rotation_angle_to({}) * 180 / M_PI;
    out.projector->camera = coaxial->projector;
    report.projector.projector = coaxial->projector;
    out.projector->rms = coaxial->rms_px;
    if (turn > 0.05) {
      // Turned about the shared centre (a beam splitter's alignment): the pinhole
      // block holds that pose; the map still holds at every depth.
      report.model = rig::ProjectorModel::pinhole;
      out.projector->model = rig::ProjectorModel::pinhole;
      out.projector->from_ir_left =
          geometry::RigidTransform{coaxial->R_from_camera, Eigen::Vector3d::Zero()} * cameras->rgb.from_ir_left;
    }
  }
  const std::string stem = stem_of(out_path);
  FABMARK_TRY(compensation::write_pixel_map(stem + ".pixel_map.bin", surface->map));
  FABMARK_TRY(compensation::write_colour_mixing(stem + ".colour_mixing.bin", surface->mixing));
  out.projector->pixel_map = base_name(stem) + ".pixel_map.bin";
  out.radiometry = rig::RadiometryBlock{surface->V, surface->E, surface->distance_mm, surface->gamma,
                                        base_name(stem) + ".colour_mixing.bin"};
  FABMARK_TRY(rig::write_rig_file(out_path, out));
  report.surface = std::move(*surface);
  report.seconds = static_cast<double>(monotonic_now_ns() - t0) * 1e-9;
  return report;
}

Result<RigCalibrationReport> calibrate_rig_from_terminal(const hal::Rig& rig, const RigCalibrationRun& run,
                                                         const rig::RigFile& base, const std::string& out_path) {
  TerminalOperator person(run.progress, run.stop);
  auto report = calibrate_rig(rig, person, run, base, out_path);
  person.end_line();
  return report;
}

Result<RigCalibrationReport> calibrate_virtual_rig(const rig::VirtualWorld& world, const RigCalibrationRun& run,
                                                   double frame_rate_hz, std::uint64_t seed,
                                                   const std::string& out_path) {
  sim::ChessboardTarget board;
  board.columns = run.options.board.columns;
  board.rows = run.options.board.rows;
  board.square_mm = run.options.square_mm;
  auto rig = sim::CalibrationRig::create(world, board, frame_rate_hz, seed);
  if (!rig) return rig.status();
  VirtualPersonOperator person(**rig, run.progress, run.stop);
  rig::RigFile base;
  base.virtual_world = world;
  auto report = calibrate_rig((*rig)->rig(), person, run, base, out_path);
  person.end_line();
  return report;
}

std::string default_cache_dir() {
  if (const char* c = std::getenv("FABMARK_CACHE"); c && *c) return c;
  if (const char* s = std::getenv("CACHE_DIRECTORY"); s && *s) return s;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/fabmark";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/fabmark";
  return "/tmp/fabmark-cache";
}

Result<std::string> cached_virtual_calibration(const rig::VirtualWorld& world, const std::string& cache_dir,
                                               bool progress, const std::atomic<bool>* stop) {
  rig::RigFile described;
  described.virtual_world = world;
  auto text = rig::format_rig_file(described);
  if (!text) return text.status();
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a, 64 bits
  const std::string keyed = *text + "procedure " + std::to_string(kProcedureVersion);
  for (const unsigned char ch : keyed) hash = (hash ^ ch) * 1099511628211ull;
  char name[64];
  std::snprintf(name, sizeof name, "virtual-rig-%016llx", static_cast<unsigned long long>(hash));
  std::error_code ec;
  std::filesystem::create_directories(cache_dir, ec);
  if (ec)
    return Status::error(ErrorCode::io_error, "%s: cannot create the calibration cache: %s (set FABMARK_CACHE)",
                         cache_dir.c_str(), ec.message().c_str());
  const std::string path = cache_dir + "/" + name + ".yaml";
  const std::string lock_path = cache_dir + "/" + name + ".lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Status::error(ErrorCode::io_error, "%s: %s", lock_path.c_str(), std::strerror(errno));
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }  // closing releases the flock
  } unlock{fd};
  while (::flock(fd, LOCK_EX) != 0) {
    if (errno != EINTR)
      return Status::error(ErrorCode::io_error, "%s: flock: %s", lock_path.c_str(), std::strerror(errno));
  }
  if (auto existing = rig::read_rig_file(path);
      existing && existing->radiometry && existing->projector && !existing->projector->pixel_map.empty())
    return path;
  if (progress)
    std::fprintf(stderr,
                 "calibrating the virtual rig once (cached in %s): the cameras, the projector and the radiometry, "
                 "as on a real rig\n",
                 path.c_str());
  RigCalibrationRun run;
  run.progress = progress;
  run.stop = stop;
  auto report = calibrate_virtual_rig(world, run, 10.0, 1, path);
  if (!report) return Status(report.status()).prefix("calibrating the virtual rig: ");
  if (progress)
    std::fprintf(stderr, "virtual rig calibrated in %.0f s: cameras %.3f/%.3f/%.3f px, projector %.3f px\n",
                 report->seconds, report->cameras.ir_left.rms_px, report->cameras.ir_right.rms_px,
                 report->cameras.rgb.rms_px, report->projector.reprojection_px);
  return path;
}

}  // namespace fabmark::cli
