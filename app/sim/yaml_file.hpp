// SPDX-License-Identifier: MIT
// Opens a YAML file for cv::FileStorage reading: size-limited read (bad input never
// makes us allocate without bound), then parsing from memory, with OpenCV's parse
// exceptions turned into a Status that names the file.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>

#include "platform/status.hpp"

namespace fabmark::sim {

Status open_yaml(const std::string& path, std::size_t max_bytes, cv::FileStorage& fs);

}  // namespace fabmark::sim
