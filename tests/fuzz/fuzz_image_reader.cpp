// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to the image decoder (PNG, JPEG, PGM, PPM).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "app/image/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)fabmark::image::decode_image(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  return 0;
}
