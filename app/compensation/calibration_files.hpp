// SPDX-License-Identifier: MIT
// The compensation's calibration files, kept beside the rig calibration: the
// Gray-code pixel map and the colour mixing (V, E, distance per pixel). Binary, so a
// 1280x960 map loads in milliseconds at boot: an 8-byte magic, a version, a byte
// order mark, the sizes, then the arrays (little endian). Written atomically
// (platform/atomic_file.hpp); every read checks sizes and values and names the file.
#pragma once

#include <string>

#include "app/compensation/colour_mixing.hpp"
#include "app/compensation/pixel_map.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

Status write_pixel_map(const std::string& path, const PixelMap& map);
Result<PixelMap> read_pixel_map(const std::string& path);

Status write_colour_mixing(const std::string& path, const ColourMixing& mixing);
Result<ColourMixing> read_colour_mixing(const std::string& path);

}  // namespace fabmark::compensation
