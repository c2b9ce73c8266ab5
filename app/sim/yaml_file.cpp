// SPDX-License-Identifier: MIT
#include "app/sim/yaml_file.hpp"

#include "platform/atomic_file.hpp"

namespace fabmark::sim {

Status open_yaml(const std::string& path, std::size_t max_bytes, cv::FileStorage& fs) {
  auto text = read_file(path, max_bytes);
  if (!text) return text.status();
  try {
    if (!fs.open(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML)) {
      return Status::error(ErrorCode::parse_error, "%s: not a YAML file cv::FileStorage can read", path.c_str());
    }
  } catch (const cv::Exception& e) {
    return Status::error(ErrorCode::parse_error, "%s: YAML syntax error: %s", path.c_str(), e.what());
  }
  return Status::ok();
}

}  // namespace fabmark::sim
