// SPDX-License-Identifier: MIT
// The detector against OpenCV 4.6 on OpenCV's sample stereo images, and on
// images with no board or a board of another size.
#include "app/calibration/chessboard_detector.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "app/image/image_io.hpp"
#include "opencv_reference.hpp"

namespace fabmark::calibration {
namespace {

using testing::reference_corners;
using testing::stereo_ids;
using testing::stereo_image;

TEST(ChessboardDetector, FindsTheBoardWhereOpenCvDoesWithTheSameCorners) {
  double sum = 0, worst = 0;
  int count = 0, found = 0;
  for (const std::string side : {"left", "right"}) {
    const auto ref = reference_corners(side);
    ASSERT_EQ(ref.size(), 13u) << side;
    for (const auto& id : stereo_ids()) {
      const std::string path = stereo_image(side, id);
      const auto img = image::read_image(path);
      ASSERT_TRUE(img.is_ok()) << img.status().message();
      const auto corners = find_chessboard(*img, {9, 6}, {}, path);
      ASSERT_TRUE(corners.is_ok()) << corners.status().message();
      ++found;
      const auto& r = ref.at(side + id + ".jpg");
      ASSERT_EQ(corners->size(), r.size());
      double image_sum = 0;
      for (std::size_t k = 0; k < r.size(); ++k) {
        const double d = ((*corners)[k] - r[k]).norm();
        image_sum += d;
        worst = std::max(worst, d);
      }
      EXPECT_LT(image_sum / r.size(), 0.1) << path << ": order or position differs from OpenCV's";
      sum += image_sum;
      count += static_cast<int>(r.size());
    }
  }
  EXPECT_EQ(found, 26);
  const double mean = sum / count;
  std::printf("corner difference from OpenCV: mean %.4f px, worst %.4f px over %d corners\n", mean, worst, count);
  EXPECT_LT(mean, 0.1);
}

cv::Mat grey(const std::string& path) {
  auto img = image::read_image(path);
  EXPECT_TRUE(img.is_ok()) << img.status().message();
  return img ? *img : cv::Mat();
}

// left01.jpg with the board covered by a flat grey polygon: all the clutter of
// a real photo, no board.
cv::Mat board_removed() {
  cv::Mat img = grey(stereo_image("left", "01")).clone();
  const auto& c = reference_corners("left").at("left01.jpg");
  // Corners 0, 8, 53, 45 bound the inner grid; push them out by 1.5 squares.
  const Eigen::Vector2d mid = (c[0] + c[8] + c[53] + c[45]) / 4;
  std::vector<cv::Point> poly;
  for (int k : {0, 8, 53, 45}) {
    const Eigen::Vector2d p = mid + (c[k] - mid) * 1.5;
    poly.emplace_back(static_cast<int>(p.x()), static_cast<int>(p.y()));
  }
  cv::fillConvexPoly(img, poly, cv::Scalar(128));
  return img;
}

TEST(ChessboardDetector, ReportsNotFoundWhenThereIsNoBoard) {
  const auto a = find_chessboard(board_removed(), {9, 6}, {}, "covered.png");
  ASSERT_FALSE(a.is_ok());
  EXPECT_EQ(a.status().code(), ErrorCode::not_found);
  EXPECT_NE(a.status().message().find("covered.png: no 9x6 chessboard found"), std::string::npos)
      << a.status().message();

  cv::Mat noise(480, 640, CV_8U);
  cv::randu(noise, 0, 256);
  EXPECT_EQ(find_chessboard(noise, {9, 6}, {}, "noise").status().code(), ErrorCode::not_found);
  EXPECT_EQ(find_chessboard(cv::Mat(480, 640, CV_8U, cv::Scalar(200)), {9, 6}, {}, "flat").status().code(),
            ErrorCode::not_found);
}

TEST(ChessboardDetector, RejectsABoardOfAnotherSize) {
  const cv::Mat img = grey(stereo_image("left", "01"));
  for (const BoardSize wrong : {BoardSize{8, 6}, BoardSize{9, 5}, BoardSize{10, 7}, BoardSize{7, 4}}) {
    const auto r = find_chessboard(img, wrong, {}, "left01.jpg");
    ASSERT_FALSE(r.is_ok()) << wrong.columns << "x" << wrong.rows;
    EXPECT_EQ(r.status().code(), ErrorCode::not_found);
    EXPECT_NE(r.status().message().find("left01.jpg: no "), std::string::npos) << r.status().message();
  }
  // The same board described row-for-column is still the board.
  const auto t = find_chessboard(img, {6, 9}, {}, "left01.jpg");
  ASSERT_TRUE(t.is_ok()) << t.status().message();
  EXPECT_EQ(t->size(), 54u);
}

TEST(ChessboardDetector, NoSampleImageYieldsABoardOneRowTooSmallOrTooLarge) {
  // One row too few: a binarisation that loses the board's narrow edge
  // squares sees exactly that grid. One row too many: a stray blob below the
  // board makes its outline look like a row. Neither may be reported.
  for (const std::string side : {"left", "right"}) {
    for (const auto& id : stereo_ids()) {
      const cv::Mat img = grey(stereo_image(side, id));
      for (const BoardSize wrong : {BoardSize{8, 6}, BoardSize{9, 7}}) {
        const auto r = find_chessboard(img, wrong, {}, side + id);
        EXPECT_FALSE(r.is_ok()) << side << id << " " << wrong.columns << "x" << wrong.rows;
      }
    }
  }
}

TEST(ChessboardDetector, RejectsUnusableInput) {
  EXPECT_EQ(find_chessboard(cv::Mat(), {9, 6}, {}, "empty").status().code(), ErrorCode::invalid_argument);
  EXPECT_EQ(find_chessboard(cv::Mat(48, 64, CV_32F), {9, 6}, {}, "float").status().code(), ErrorCode::invalid_argument);
  EXPECT_EQ(find_chessboard(cv::Mat(48, 64, CV_8U), {1, 6}, {}, "tiny board").status().code(),
            ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace fabmark::calibration
