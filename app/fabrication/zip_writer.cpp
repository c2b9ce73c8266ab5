// SPDX-License-Identifier: MIT
#include "app/fabrication/zip_writer.hpp"

#include <cstdint>
#include <limits>

#include "app/image/png_writer.hpp"

namespace fabmark::fabrication {
namespace {

// PKWARE APPNOTE 4.3: little-endian fields.
void put16(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>((v >> 8) & 0xff));
}
void put32(std::string& out, std::uint32_t v) {
  put16(out, v & 0xffff);
  put16(out, v >> 16);
}

constexpr std::uint32_t kDosTime = 0;                        // 00:00:00
constexpr std::uint32_t kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01: reproducible archives
constexpr std::uint32_t kVersion = 20;                       // 2.0: what stored entries need
constexpr std::uint32_t kUtf8Names = 1u << 11;

}  // namespace

Status ZipWriter::add(std::string_view name, std::string_view data) {
  constexpr auto kMax = std::numeric_limits<std::uint32_t>::max();
  if (name.empty() || name.front() == '/' || name.size() > 0xffff) {
    return Status::error(ErrorCode::invalid_argument, "zip entry '%.*s': expected a relative name",
                         static_cast<int>(name.size()), name.data());
  }
  if (data.size() >= kMax || body_.size() + data.size() + name.size() + 30 >= kMax) {
    return Status::error(ErrorCode::out_of_range, "zip entry '%.*s': the archive would pass 4 GiB (no zip64)",
                         static_cast<int>(name.size()), name.data());
  }
  Entry e;
  e.name = std::string(name);
  e.crc = image::crc32(reinterpret_cast<const unsigned char*>(data.data()), data.size());
  e.size = static_cast<std::uint32_t>(data.size());
  e.offset = static_cast<std::uint32_t>(body_.size());
  put32(body_, 0x04034b50);  // local file header
  put16(body_, kVersion);
  put16(body_, kUtf8Names);
  put16(body_, 0);  // stored
  put16(body_, kDosTime);
  put16(body_, kDosDate);
  put32(body_, e.crc);
  put32(body_, e.size);  // compressed
  put32(body_, e.size);  // uncompressed
  put16(body_, static_cast<std::uint32_t>(e.name.size()));
  put16(body_, 0);  // extra field
  body_ += e.name;
  body_.append(data);
  entries_.push_back(std::move(e));
  return Status::ok();
}

Result<std::string> ZipWriter::finish() const {
  std::string out = body_;
  const auto directory = static_cast<std::uint32_t>(out.size());
  for (const auto& e : entries_) {
    put32(out, 0x02014b50);  // central directory header
    put16(out, kVersion);    // made by (MS-DOS attributes)
    put16(out, kVersion);    // needed
    put16(out, kUtf8Names);
    put16(out, 0);
    put16(out, kDosTime);
    put16(out, kDosDate);
    put32(out, e.crc);
    put32(out, e.size);
    put32(out, e.size);
    put16(out, static_cast<std::uint32_t>(e.name.size()));
    put16(out, 0);  // extra
    put16(out, 0);  // comment
    put16(out, 0);  // disk
    put16(out, 0);  // internal attributes
    put32(out, 0);  // external attributes
    put32(out, e.offset);
    out += e.name;
  }
  if (out.size() >= std::numeric_limits<std::uint32_t>::max() || entries_.size() > 0xffff) {
    return Status::error(ErrorCode::out_of_range, "zip: the archive would pass 4 GiB or 65535 entries (no zip64)");
  }
  const auto directory_size = static_cast<std::uint32_t>(out.size()) - directory;
  put32(out, 0x06054b50);  // end of central directory
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint32_t>(entries_.size()));
  put16(out, static_cast<std::uint32_t>(entries_.size()));
  put32(out, directory_size);
  put32(out, directory);
  put16(out, 0);  // comment length
  return out;
}

}  // namespace fabmark::fabrication
