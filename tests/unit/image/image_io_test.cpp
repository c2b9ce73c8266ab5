// SPDX-License-Identifier: MIT
#include "app/image/image_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "app/image/png_writer.hpp"

namespace fabmark::image {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("fabmark_img_" + std::to_string(::getpid()) + "_" + name)).string();
}

cv::Mat gradient(int type) {
  cv::Mat m(37, 53, type);
  const int ch = m.channels();
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      for (int c = 0; c < ch; ++c) {
        const int v = (x * 7 + y * 13 + c * 50) % 256;
        if (m.depth() == CV_16U) {
          m.ptr<std::uint16_t>(y)[x * ch + c] = static_cast<std::uint16_t>(v * 257 + c);
        } else {
          m.ptr<std::uint8_t>(y)[x * ch + c] = static_cast<std::uint8_t>(v);
        }
      }
    }
  }
  return m;
}

TEST(ImageIo, LosslessFormatsRoundTripBitExactly) {
  const struct {
    int type;
    const char* ext;
  } cases[] = {{CV_8UC1, "png"}, {CV_8UC3, "png"},  {CV_8UC4, "png"}, {CV_16UC1, "png"}, {CV_16UC3, "png"},
               {CV_8UC1, "pgm"}, {CV_16UC1, "pgm"}, {CV_8UC3, "ppm"}, {CV_16UC3, "ppm"}};
  for (const auto& c : cases) {
    const cv::Mat img = gradient(c.type);
    const std::string path = temp_path(std::string("rt.") + c.ext);
    ASSERT_TRUE(write_image(path, img).is_ok()) << c.ext;
    const auto back = read_image(path);
    ASSERT_TRUE(back.is_ok()) << back.status().message();
    ASSERT_EQ(back->type(), img.type()) << c.ext;
    EXPECT_EQ(cv::norm(*back, img, cv::NORM_INF), 0.0) << c.ext << " type " << c.type;
    std::filesystem::remove(path);
  }
}

TEST(ImageIo, PngBytesFollowTheSpec) {
  const auto bytes = encode_image(gradient(CV_16UC1), "png");
  ASSERT_TRUE(bytes.is_ok());
  const std::string& b = *bytes;
  EXPECT_EQ(b.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(b.substr(12, 4), "IHDR");
  EXPECT_EQ(static_cast<unsigned char>(b[24]), 16);  // bit depth
  EXPECT_EQ(static_cast<unsigned char>(b[25]), 0);   // greyscale
  // CRC-32 check value from the PNG specification's reference algorithm.
  EXPECT_EQ(crc32(reinterpret_cast<const unsigned char*>("123456789"), 9), 0xCBF43926u);
  EXPECT_EQ(b.substr(b.size() - 8, 4), "IEND");
}

TEST(ImageIo, JpegRoundTripIsClose) {
  const cv::Mat img = gradient(CV_8UC3);
  const std::string path = temp_path("rt.jpg");
  ASSERT_TRUE(write_image(path, img, 95).is_ok());
  const auto back = read_image(path);
  ASSERT_TRUE(back.is_ok());
  ASSERT_EQ(back->type(), CV_8UC3);
  EXPECT_LT(cv::norm(*back, img, cv::NORM_L1) / static_cast<double>(img.total() * 3), 12.0);
  std::filesystem::remove(path);
}

TEST(ImageIo, BadInputIsRejected) {
  EXPECT_FALSE(decode_image("", "e.png").is_ok());
  EXPECT_FALSE(decode_image("not an image at all", "x.png").is_ok());
  EXPECT_FALSE(decode_image("P5\n100 100\n255\nshort", "t.pgm").is_ok());
  EXPECT_FALSE(decode_image("P5\n99999999 99999999\n255\n", "huge.pgm").is_ok());
  EXPECT_FALSE(decode_image("P6\n2 2\n70000\n", "maxval.ppm").is_ok());
  auto png = encode_image(gradient(CV_8UC1), "png");
  ASSERT_TRUE(png.is_ok());
  EXPECT_FALSE(decode_image(png->substr(0, png->size() / 2), "half.png").is_ok());
  EXPECT_FALSE(write_image(temp_path("x.bmp"), gradient(CV_8UC1)).is_ok());
  EXPECT_FALSE(write_image(temp_path("x.jpg"), gradient(CV_16UC1)).is_ok());
  EXPECT_EQ(read_image("/no/such.png").status().code(), ErrorCode::not_found);
}

TEST(ImageIo, SizeRefusalsStateTheLimit) {
  // A real PNG's header with width and height rewritten to 100000 (CRC left stale:
  // the size is refused before the chunk is checked).
  auto png = encode_image(gradient(CV_8UC1), "png");
  ASSERT_TRUE(png.is_ok());
  std::string huge = *png;
  for (const std::size_t at : {16u, 20u}) {
    const std::uint32_t v = 100000;
    for (std::size_t i = 0; i < 4; ++i) huge[at + i] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
  }
  EXPECT_EQ(decode_image(huge, "huge.png").status().message(),
            "huge.png: PNG size 100000x100000 is more than the 2^28 pixels allowed");
  EXPECT_EQ(decode_image(huge, "huge.png").status().code(), ErrorCode::out_of_range);
  EXPECT_EQ(decode_image("P5\n99999999 99999999\n255\n", "huge.pgm").status().message(),
            "huge.pgm: PNM size 99999999x99999999 is not between 1x1 and 2^28 pixels");
}

}  // namespace
}  // namespace fabmark::image
