// SPDX-License-Identifier: MIT
#include "app/image/png_writer.hpp"

#include <array>
#include <cstdlib>
#include <vector>

extern "C" unsigned char* stbi_zlib_compress(unsigned char* data, int data_len, int* out_len, int quality);

namespace fabmark::image {
namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;  // PNG spec, annex D
    t[n] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

void put_be32(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>(v >> 24));
  out.push_back(static_cast<char>(v >> 16));
  out.push_back(static_cast<char>(v >> 8));
  out.push_back(static_cast<char>(v));
}

void put_chunk(std::string& out, const char type[4], const unsigned char* data, std::size_t size) {
  put_be32(out, static_cast<std::uint32_t>(size));
  const std::size_t start = out.size();
  out.append(type, 4);
  out.append(reinterpret_cast<const char*>(data), size);
  put_be32(out, crc32(reinterpret_cast<const unsigned char*>(out.data() + start), size + 4));
}

}  // namespace

std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc) {
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = kCrcTable[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Result<std::string> encode_png(const cv::Mat& img) {
  const int channels = img.channels();
  const bool sixteen = img.depth() == CV_16U;
  const int colour_type = channels == 1 ? 0 : channels == 2 ? 4 : channels == 3 ? 2 : 6;
  const std::size_t row_bytes =
      static_cast<std::size_t>(img.cols) * static_cast<std::size_t>(channels) * (sixteen ? 2 : 1);
  // Filter type 0 (None) on every row keeps the encoder simple and exact.
  std::vector<unsigned char> raw((row_bytes + 1) * static_cast<std::size_t>(img.rows));
  for (int y = 0; y < img.rows; ++y) {
    unsigned char* dst = raw.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    dst[0] = 0;
    const unsigned char* src = img.ptr<unsigned char>(y);
    if (sixteen) {
      for (std::size_t i = 0; i < row_bytes; i += 2) {  // PNG samples are big endian
        dst[1 + i] = src[i + 1];
        dst[2 + i] = src[i];
      }
    } else {
      std::copy(src, src + row_bytes, dst + 1);
    }
  }
  if (raw.size() > static_cast<std::size_t>(INT32_MAX)) return Status::error(ErrorCode::out_of_range, "PNG too large");
  int zlen = 0;
  unsigned char* z = stbi_zlib_compress(raw.data(), static_cast<int>(raw.size()), &zlen, 6);
  if (z == nullptr) return Status::error(ErrorCode::internal, "PNG: deflate failed");

  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::array<unsigned char, 13> ihdr{};
  auto be = [&ihdr](int at, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) ihdr[static_cast<std::size_t>(at + k)] = static_cast<unsigned char>(v >> (24 - 8 * k));
  };
  be(0, static_cast<std::uint32_t>(img.cols));
  be(4, static_cast<std::uint32_t>(img.rows));
  ihdr[8] = sixteen ? 16 : 8;
  ihdr[9] = static_cast<unsigned char>(colour_type);
  put_chunk(out, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(out, "IDAT", z, static_cast<std::size_t>(zlen));
  std::free(z);  // stb allocates with malloc (STBIW_MALLOC default)
  put_chunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace fabmark::image
