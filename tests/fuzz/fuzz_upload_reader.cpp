// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to the control page's upload decoder: the byte limit, the
// PNG / JPEG header read, the size check and the bounded decode.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "app/control/upload_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A smaller side than the appliance's 4096 so the fuzzer spends its time in the
  // checks and the decoder, not in allocating 64 MiB pictures.
  const fabmark::control::UploadLimits limits{std::size_t{1} << 20, 1024};
  (void)fabmark::control::decode_upload(std::string_view(reinterpret_cast<const char*>(data), size), limits);
  return 0;
}
