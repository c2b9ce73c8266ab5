// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to fabmarkd's config reader (YAML through cv::FileStorage,
// every key typed and ranged, the texture chosen): no crash, no exception escaping.
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/cli/daemon_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)fabmark::cli::parse_config(text, "fuzz.yaml");
  return 0;
}
