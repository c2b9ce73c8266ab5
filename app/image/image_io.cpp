// SPDX-License-Identifier: MIT
#include "app/image/image_io.hpp"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>

#include "app/image/png_writer.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::image {
namespace {

constexpr std::size_t kMaxImageFileBytes = std::size_t{512} << 20;
constexpr long long kMaxPixels = 1LL << 28;  // 16k x 16k: beyond this is a lie or a mistake

std::string lower_extension(std::string_view path) {
  const auto dot = path.rfind('.');
  if (dot == std::string_view::npos) return {};
  std::string ext(path.substr(dot + 1));
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Netpbm header token, skipping whitespace and '#' comments.
bool pnm_token(std::string_view b, std::size_t& pos, long long& value) {
  for (;;) {
    while (pos < b.size() && std::isspace(static_cast<unsigned char>(b[pos]))) ++pos;
    if (pos < b.size() && b[pos] == '#') {
      while (pos < b.size() && b[pos] != '\n') ++pos;
      continue;
    }
    break;
  }
  if (pos >= b.size() || !std::isdigit(static_cast<unsigned char>(b[pos]))) return false;
  value = 0;
  while (pos < b.size() && std::isdigit(static_cast<unsigned char>(b[pos]))) {
    value = value * 10 + (b[pos] - '0');
    if (value > (1LL << 40)) return false;
    ++pos;
  }
  return true;
}

Result<cv::Mat> decode_pnm(std::string_view b, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  const int channels = b[1] == '5' ? 1 : 3;
  std::size_t pos = 2;
  long long w = 0, h = 0, maxval = 0;
  if (!pnm_token(b, pos, w) || !pnm_token(b, pos, h) || !pnm_token(b, pos, maxval)) {
    return Status::error(ErrorCode::parse_error, "%.*s: PNM header must give width, height and maxval", nl,
                         name.data());
  }
  if (w <= 0 || h <= 0 || w * h > kMaxPixels) {
    return Status::error(ErrorCode::out_of_range, "%.*s: PNM size %lldx%lld is not between 1x1 and 2^28 pixels", nl,
                         name.data(), w, h);
  }
  if (maxval <= 0 || maxval > 65535) {
    return Status::error(ErrorCode::out_of_range, "%.*s: PNM maxval %lld; expected 1 to 65535", nl, name.data(),
                         maxval);
  }
  ++pos;  // the single whitespace after maxval
  const int bytes_per_sample = maxval > 255 ? 2 : 1;
  const auto need = static_cast<std::size_t>(w * h * channels * bytes_per_sample);
  if (pos > b.size() || b.size() - pos < need) {
    return Status::error(ErrorCode::parse_error, "%.*s: PNM data has %zu bytes; %lldx%lld needs %zu (truncated?)", nl,
                         name.data(), pos > b.size() ? 0 : b.size() - pos, w, h, need);
  }
  cv::Mat m(static_cast<int>(h), static_cast<int>(w), CV_MAKETYPE(bytes_per_sample == 2 ? CV_16U : CV_8U, channels));
  const auto* src = reinterpret_cast<const unsigned char*>(b.data() + pos);
  if (bytes_per_sample == 1) {
    std::memcpy(m.data, src, need);
  } else {
    auto* dst = reinterpret_cast<std::uint16_t*>(m.data);
    for (std::size_t i = 0; i < need / 2; ++i) dst[i] = static_cast<std::uint16_t>((src[2 * i] << 8) | src[2 * i + 1]);
  }
  if (channels == 3) cv::cvtColor(m, m, cv::COLOR_RGB2BGR);
  return m;
}

cv::Mat to_file_order(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 3) {
    cv::cvtColor(image, out, cv::COLOR_BGR2RGB);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2RGBA);
  } else {
    out = image.isContinuous() ? image : image.clone();
  }
  return out;
}

// Width and height from a PNG's IHDR chunk (big-endian, at bytes 16 and 20), or
// nothing if the bytes do not start like a PNG.
std::optional<std::pair<long long, long long>> png_header_size(std::string_view bytes) {
  static constexpr std::string_view kSignature("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  if (bytes.size() < 24 || bytes.substr(0, 16) != kSignature) return std::nullopt;
  auto be32 = [&](std::size_t at) {
    long long v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return std::pair{be32(16), be32(20)};
}

void append_to_string(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

}  // namespace

Result<ImageHeader> read_png_or_jpeg_header(std::string_view bytes, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  ImageHeader h;
  if (bytes.size() >= 8 && bytes.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) {
    h.format = "PNG";
  } else if (bytes.size() >= 3 && bytes.substr(0, 3) == std::string_view("\xff\xd8\xff", 3)) {
    h.format = "JPEG";
  } else {
    return Status::error(ErrorCode::unsupported, "%.*s: not a PNG or JPEG image (its first bytes are neither's)", nl,
                         name.data());
  }
  if (bytes.size() > static_cast<std::size_t>(INT32_MAX))
    return Status::error(ErrorCode::out_of_range, "%.*s: %zu bytes; an image may have at most 2^31 - 1", nl,
                         name.data(), bytes.size());
  if (h.format[0] == 'P') {
    // The size from IHDR itself: stb refuses a header that declares too much.
    const auto png = png_header_size(bytes);
    if (!png || png->first <= 0 || png->second <= 0 || png->first > INT32_MAX || png->second > INT32_MAX)
      return Status::error(ErrorCode::parse_error, "%.*s: a PNG without a valid IHDR header", nl, name.data());
    h.width = static_cast<int>(png->first);
    h.height = static_cast<int>(png->second);
    h.channels = 0;  // known after decoding
    return h;
  }
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  if (stbi_info_from_memory(data, static_cast<int>(bytes.size()), &h.width, &h.height, &h.channels) == 0)
    return Status::error(ErrorCode::parse_error, "%.*s: a JPEG whose header cannot be read (%s)", nl, name.data(),
                         stbi_failure_reason());
  return h;
}

Result<cv::Mat> decode_image(std::string_view bytes, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  if (bytes.empty()) return Status::error(ErrorCode::parse_error, "%.*s: the file is empty", nl, name.data());
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6')) return decode_pnm(bytes, name);
  if (bytes.size() > static_cast<std::size_t>(INT32_MAX)) {
    return Status::error(ErrorCode::out_of_range, "%.*s: %zu bytes; an image may have at most 2^31 - 1", nl,
                         name.data(), bytes.size());
  }
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int len = static_cast<int>(bytes.size());
  int w = 0, h = 0, n = 0;
  if (stbi_info_from_memory(data, len, &w, &h, &n) == 0) {
    // stb refuses a PNG whose header declares more than it decodes ("too large"):
    // that is a size refusal, not "not a PNG".
    const auto png = png_header_size(bytes);
    if (png && (png->first > kMaxPixels || png->second > kMaxPixels || png->first * png->second > kMaxPixels)) {
      return Status::error(ErrorCode::out_of_range, "%.*s: PNG size %lldx%lld is more than the 2^28 pixels allowed", nl,
                           name.data(), png->first, png->second);
    }
    return Status::error(ErrorCode::parse_error, "%.*s: not a PNG, JPEG, PGM or PPM image (%s)", nl, name.data(),
                         stbi_failure_reason());
  }
  if (w <= 0 || h <= 0 || static_cast<long long>(w) * h > kMaxPixels) {
    return Status::error(ErrorCode::out_of_range, "%.*s: image size %dx%d is not between 1x1 and 2^28 pixels", nl,
                         name.data(), w, h);
  }
  const bool sixteen = stbi_is_16_bit_from_memory(data, len) != 0;
  std::unique_ptr<void, void (*)(void*)> pixels(
      sixteen ? static_cast<void*>(stbi_load_16_from_memory(data, len, &w, &h, &n, 0))
              : static_cast<void*>(stbi_load_from_memory(data, len, &w, &h, &n, 0)),
      stbi_image_free);
  if (!pixels) {
    return Status::error(ErrorCode::parse_error, "%.*s: cannot decode (%s)", nl, name.data(), stbi_failure_reason());
  }
  const cv::Mat wrapped(h, w, CV_MAKETYPE(sixteen ? CV_16U : CV_8U, n), pixels.get());
  cv::Mat out;
  switch (n) {
    case 3: cv::cvtColor(wrapped, out, cv::COLOR_RGB2BGR); break;
    case 4: cv::cvtColor(wrapped, out, cv::COLOR_RGBA2BGRA); break;
    default: out = wrapped.clone(); break;
  }
  return out;
}

Result<cv::Mat> read_image(const std::string& path) {
  auto bytes = read_file(path, kMaxImageFileBytes);
  if (!bytes) return bytes.status();
  return decode_image(*bytes, path);
}

Result<std::string> encode_image(const cv::Mat& image, std::string_view extension, int jpeg_quality) {
  if (image.empty()) return Status::error(ErrorCode::invalid_argument, "cannot write an empty image");
  const int depth = image.depth();
  const int channels = image.channels();
  if (depth != CV_8U && depth != CV_16U) {
    return Status::error(ErrorCode::unsupported, "images are written as 8- or 16-bit; convert first (depth %d)", depth);
  }
  if (channels != 1 && channels != 3 && channels != 4 && !(channels == 2 && extension == "png")) {
    return Status::error(ErrorCode::unsupported, "%d channels cannot be written as .%.*s", channels,
                         static_cast<int>(extension.size()), extension.data());
  }
  const cv::Mat file = to_file_order(image);
  std::string out;
  if (extension == "png") {
    return encode_png(file);
  }
  if (extension == "jpg" || extension == "jpeg") {
    if (depth != CV_8U) return Status::error(ErrorCode::unsupported, "JPEG is 8-bit only; write 16-bit images as PNG");
    if (channels == 4) return Status::error(ErrorCode::unsupported, "JPEG has no alpha; drop the alpha channel first");
    const int q = std::clamp(jpeg_quality, 1, 100);
    if (stbi_write_jpg_to_func(append_to_string, &out, file.cols, file.rows, channels, file.data, q) == 0) {
      return Status::error(ErrorCode::internal, "JPEG encoder failed");
    }
    return out;
  }
  if (extension == "pgm" || extension == "ppm") {
    const bool ppm = extension == "ppm";
    if ((ppm && channels != 3) || (!ppm && channels != 1)) {
      return Status::error(ErrorCode::unsupported, ".pgm takes 1 channel and .ppm 3 (this image has %d)", channels);
    }
    const bool sixteen = depth == CV_16U;
    out = (ppm ? "P6\n" : "P5\n") + std::to_string(file.cols) + " " + std::to_string(file.rows) + "\n" +
          (sixteen ? "65535\n" : "255\n");
    const std::size_t samples = file.total() * static_cast<std::size_t>(channels);
    if (sixteen) {
      const auto* s = reinterpret_cast<const std::uint16_t*>(file.data);
      for (std::size_t i = 0; i < samples; ++i) {
        out.push_back(static_cast<char>(s[i] >> 8));  // Netpbm is big endian
        out.push_back(static_cast<char>(s[i] & 0xff));
      }
    } else {
      out.append(reinterpret_cast<const char*>(file.data), samples);
    }
    return out;
  }
  return Status::error(ErrorCode::unsupported, "unknown image type '.%.*s'; expected .png, .jpg, .pgm or .ppm",
                       static_cast<int>(extension.size()), extension.data());
}

Status write_image(const std::string& path, const cv::Mat& image, int jpeg_quality) {
  auto bytes = encode_image(image, lower_extension(path), jpeg_quality);
  if (!bytes) {
    Status s = bytes.status();
    return s.prefix("%s: ", path.c_str());
  }
  return write_file_atomic(path, *bytes);
}

}  // namespace fabmark::image
