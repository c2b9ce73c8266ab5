// SPDX-License-Identifier: MIT
// The rig file of `fabmark bench hil`: which devices the bench opens (YAML read
// with cv::FileStorage; keys in drivers/README.md). Only what is listed is measured.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "drivers/drm/drm_config.hpp"
#include "drivers/gpiod/gpiod_strobe.hpp"
#include "drivers/v4l2/v4l2_config.hpp"
#include "hal/strobe.hpp"

namespace fabmark::cli {

struct BenchCamera {
  std::string name;
  drivers::v4l2::V4l2Config config;
};

struct BenchRig {
  std::vector<BenchCamera> cameras;  // the first two are the stereo pair
  std::optional<drivers::gpiod::GpiodStrobeConfig> strobe;
  hal::StrobePulse pulse;
  std::optional<drivers::drm::DrmConfig> projector;
};

Result<BenchRig> load_bench_rig(const std::string& path);

}  // namespace fabmark::cli
