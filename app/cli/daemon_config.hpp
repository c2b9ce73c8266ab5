// SPDX-License-Identifier: MIT
// fabmarkd's config file (the keys and their ranges: daemon_config_schema.cpp, the
// README): read and checked here, apart from the daemon, so that the reader can be
// tested and fuzzed on its own.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/compensation/surface_texture.hpp"
#include "app/compensation/texture_library.hpp"
#include "app/markers/marker_geometry.hpp"
#include "platform/status.hpp"

namespace fabmark::cli {

struct DaemonConfig {
  std::string rig = "virtual";
  std::string layout;
  std::vector<std::string> further_layouts;  // further printed objects' layout files
  std::string object = "cone";
  markers::Appearance appearance = markers::Appearance::naive;
  compensation::SurfaceTexture texture;
  std::shared_ptr<compensation::TextureLibrary> textures;  // the image texture.image names, if any
  double rate_hz = 0;
  int seed = 1;
  bool compensation = false;
  std::string calibration_dir;  // empty: cli::default_cache_dir()
  double hold_pose_s = 0.5;
  std::string scanout_copy;  // a PPM of what the projector scans out (writeback), rewritten each period
  double scanout_copy_period_s = 1.0;
  // The control page (app/control): off unless asked for.
  bool control_page = false;
  std::string control_address = "127.0.0.1";
  int control_port = 8080;         // 0: any free port (fabmarkd prints the address)
  std::string control_token_file;  // empty: control-token in the calibration/cache directory
  std::string texture_folder;      // uploads; empty: textures/ in the calibration/cache directory
  // The loop's two real-time threads (pipeline::ApplianceConfig): CPU (-1: any)
  // and SCHED_FIFO priority (0: normal scheduling).
  int capture_cpu = -1;
  int process_cpu = -1;
  int capture_priority = 60;
  int process_priority = 55;
};

// Reads and checks the config at `path`: every key known, typed and ranged.
Result<DaemonConfig> read_config(const std::string& path);
// The same from text already in memory; `path` is used in messages.
Result<DaemonConfig> parse_config(const std::string& text, const std::string& path);

}  // namespace fabmark::cli
