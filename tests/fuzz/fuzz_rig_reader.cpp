// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to the rig file reader (YAML through cv::FileStorage, then
// every block's keys, types and ranges): no crash, no OpenCV exception escaping.
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/rig/rig_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)fabmark::rig::parse_rig_file(text, "fuzz.yaml");
  return 0;
}
