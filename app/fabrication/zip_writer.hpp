// SPDX-License-Identifier: MIT
// A zip archive of stored (uncompressed) entries, the container of a 3MF package
// (Open Packaging Conventions). Stored is valid zip for every reader; the large
// parts of our packages (meshes as XML) would shrink with deflate, which stb has,
// but a 3MF must stay readable by slicers' own zip code, and stored entries are
// what every one of them reads. CRC-32 is the zip/PNG polynomial
// (image::crc32). No zip64: an entry or archive over 4 GiB is refused.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::fabrication {

class ZipWriter {
 public:
  // `name` uses '/' and no leading '/'.
  Status add(std::string_view name, std::string_view data);
  // The whole archive: local entries, central directory, end record.
  [[nodiscard]] Result<std::string> finish() const;

 private:
  struct Entry {
    std::string name;
    std::uint32_t crc = 0;
    std::uint32_t size = 0;
    std::uint32_t offset = 0;
  };
  std::string body_;
  std::vector<Entry> entries_;
};

}  // namespace fabmark::fabrication
