// SPDX-License-Identifier: MIT
// `fabmark calibrate rig` as a function: the three steps of the calibration on
// the rig (pipeline/rig_calibration.hpp), each saved into the rig file as soon as
// it is done (atomically; the per-pixel map and V, E beside it), on the hardware
// rig or on the virtual one (whose person follows the cues). Also what
// `fabmark run` and the evals call to get a calibrated virtual rig.
#pragma once

#include <atomic>
#include <string>

#include "app/pipeline/rig_calibration.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark::cli {

enum class ProjectorChoice : std::uint8_t { automatic, coaxial, pinhole };

struct RigCalibrationRun {
  pipeline::RigCalibrationOptions options;
  ProjectorChoice projector = ProjectorChoice::automatic;
  // A projector whose optical centre is this close to the RGB camera's is coaxial
  // (the paper's beam splitter): the pixel map then holds at every depth.
  double coaxial_within_mm = 5;
  bool progress = true;                     // a live status line on stderr
  const std::atomic<bool>* stop = nullptr;  // set (by a signal handler): the run ends with ErrorCode::cancelled
};

struct RigCalibrationReport {
  pipeline::CamerasResult cameras;
  pipeline::ProjectorResult projector;
  pipeline::SurfaceResult surface;
  rig::ProjectorModel model = rig::ProjectorModel::coaxial;
  double coaxial_rms_px = -1;  // the coaxial model against the dense map (-1: not coaxial)
  double seconds = 0;          // wall time of the whole run
};

// Calibrates `rig` and writes `out_path` (and OUT.pixel_map.bin,
// OUT.colour_mixing.bin beside it). `base` supplies the devices and virtual
// sections that the written file carries over.
Result<RigCalibrationReport> calibrate_rig(const hal::Rig& rig, pipeline::CalibrationOperator& person,
                                           const RigCalibrationRun& run, const rig::RigFile& base,
                                           const std::string& out_path);

// The same on real devices, the person told what to do on the terminal.
Result<RigCalibrationReport> calibrate_rig_from_terminal(const hal::Rig& rig, const RigCalibrationRun& run,
                                                         const rig::RigFile& base, const std::string& out_path);

// The same on the virtual rig rendering `world` (its person scripted, virtual time).
Result<RigCalibrationReport> calibrate_virtual_rig(const rig::VirtualWorld& world, const RigCalibrationRun& run,
                                                   double frame_rate_hz, std::uint64_t seed,
                                                   const std::string& out_path);

// The calibrated virtual rig for `world`, calibrating it on first use: a rig file
// in `cache_dir` named by a hash of the world's description, so a changed world is
// calibrated again. Concurrent callers wait for one another (a lock file).
Result<std::string> cached_virtual_calibration(const rig::VirtualWorld& world, const std::string& cache_dir,
                                               bool progress, const std::atomic<bool>* stop = nullptr);

// Where cached calibrations go: $FABMARK_CACHE, else systemd's $CACHE_DIRECTORY (the
// unit's CacheDirectory=), else $XDG_CACHE_HOME/fabmark, else ~/.cache/fabmark.
std::string default_cache_dir();

}  // namespace fabmark::cli
