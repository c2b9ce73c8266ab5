// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to the marker layout reader (YAML through cv::FileStorage,
// markers, distance table): no crash, no OpenCV exception escaping.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "app/markers/layout_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)fabmark::markers::parse_layout(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  return 0;
}
