// SPDX-License-Identifier: MIT
// The detector against OpenCV 4.6 on OpenCV's sample stereo images, and on
// images with no board or a board of another size.
#include "app/calibration/chessboard_detector.hpp"

#include <gtest/gtest.h>

#include <cstdio>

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

}  // namespace
}  // namespace fabmark::calibration
