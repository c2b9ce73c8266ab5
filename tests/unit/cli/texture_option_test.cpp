// SPDX-License-Identifier: MIT
// `--texture NAME|FILE --specular K --viewer X,Y,Z` as fabmark run and fabmarkd read them.
#include "app/cli/texture_option.hpp"

#include <gtest/gtest.h>

#include "app/image/image_io.hpp"

namespace fabmark::cli {
namespace {

TEST(TextureOption, APatternOrAPictureAndWhereTheViewerStands) {
  auto pattern = make_texture("brick", 0.2);
  ASSERT_TRUE(pattern.is_ok()) << pattern.status().c_str();
  EXPECT_EQ(pattern->texture.pattern, compensation::Pattern::brick);
  EXPECT_EQ(pattern->texture.image, -1);
  ASSERT_NE(pattern->library, nullptr);  // empty, for pictures chosen later
  EXPECT_EQ(pattern->library->size(), 0);
  EXPECT_FALSE(pattern->texture.has_viewer);

  const std::string path = ::testing::TempDir() + "/option_picture.png";
  ASSERT_TRUE(image::write_image(path, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(50))).is_ok());
  auto picture = make_texture(path, 0, Eigen::Vector3f(10, -20, 30.5f));
  ASSERT_TRUE(picture.is_ok()) << picture.status().c_str();
  EXPECT_EQ(picture->texture.image, 0);
  ASSERT_NE(picture->library, nullptr);
  EXPECT_NE(picture->library->at(0), nullptr);
  EXPECT_TRUE(picture->texture.has_viewer);
  EXPECT_EQ(picture->texture.viewer_mm[2], 30.5f);

  const auto missing = make_texture("/nonexistent/photo.jpg", 0);
  ASSERT_FALSE(missing.is_ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/photo.jpg"), std::string_view::npos);
  const auto unknown = make_texture("zebra", 0);
  ASSERT_FALSE(unknown.is_ok());
  EXPECT_NE(unknown.status().message().find("or an image"), std::string_view::npos) << unknown.status().c_str();
}

TEST(TextureOption, TheViewerIsThreeNumbers) {
  const auto v = parse_viewer("0,-300.5,2e2");
  ASSERT_TRUE(v.is_ok()) << v.status().c_str();
  EXPECT_EQ(*v, Eigen::Vector3f(0, -300.5f, 200));
  for (const char* bad : {"", "1,2", "1,2,3,4", "1;2;3", "a,b,c", "1,2,", "1,,3", "1,2,inf"}) {
    const auto r = parse_viewer(bad);
    EXPECT_FALSE(r.is_ok()) << bad;
    if (!r.is_ok()) {
      EXPECT_NE(r.status().message().find("X,Y,Z"), std::string_view::npos);
    }
  }
}

}  // namespace
}  // namespace fabmark::cli
