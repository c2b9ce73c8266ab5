// SPDX-License-Identifier: MIT
#include "app/pipeline/rig_calibration_common.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "app/calibration/chessboard_detector.hpp"

namespace fabmark::pipeline {

Status calibration_cancelled(const char* step) {
  return Status::error(ErrorCode::cancelled, "%s: calibration interrupted; nothing of this step was saved", step);
}

double corner_motion_px(const calibration::BoardCorners& a, const calibration::BoardCorners& b) {
  if (a.size() != b.size() || a.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

Result<StillBoard> wait_for_still_board(hal::Camera& camera, bool colour, const char* name,
                                        const RigCalibrationOptions& options, CalibrationOperator& person,
                                        const std::string& what) {
  calibration::BoardCorners previous;
  char line[200];
  for (int frames = 1; frames <= options.max_frames; ++frames) {
    if (person.cancelled()) return calibration_cancelled(what.c_str());
    auto c = grab(camera, 0, colour, name);
    if (!c) return c.status();
    auto found = calibration::find_chessboard(c->image, options.board, {}, name);
    std::snprintf(line, sizeof line, "%s: frame %d, %s", what.c_str(), frames,
                  !found             ? "no board"
                  : previous.empty() ? "board found, hold still"
                                     : "board found, checking it is still");
    person.status(line);
    if (!found) {
      previous.clear();
      continue;
    }
    if (!previous.empty() && corner_motion_px(previous, *found) < options.stillness_px)
      return StillBoard{std::move(*c), std::move(*found), frames};
    previous = std::move(*found);
  }
  return Status::error(ErrorCode::not_found,
                       "%s: the %s camera did not see the %dx%d board still in %d frames: hold the whole board in "
                       "its view and keep it still",
                       what.c_str(), name, options.board.columns, options.board.rows, options.max_frames);
}

double saturated_fraction(const cv::Mat& grey) {
  if (grey.empty()) return 0;
  return static_cast<double>(cv::countNonZero(grey >= 254)) / static_cast<double>(grey.total());
}

Result<std::vector<cv::Mat>> capture_gray_code(const hal::Rig& rig, const compensation::GrayCodeLayout& layout,
                                               CalibrationOperator& person, const std::string& what) {
  const int n = layout.pattern_count();
  std::vector<cv::Mat> out;
  cv::Mat pattern;
  char line[160];
  for (int i = 0; i < n + 2; ++i) {
    if (person.cancelled()) return calibration_cancelled(what.c_str());
    if (i < n) {
      FABMARK_TRY(compensation::render_gray_code_pattern(layout, i, pattern));
    } else {
      pattern = cv::Mat(layout.projector_height, layout.projector_width, CV_8UC1, cv::Scalar(i == n ? 255 : 0));
    }
    auto vblank = show(*rig.out, pattern);
    if (!vblank) return vblank.status();
    auto c = grab(*rig.rgb, *vblank, true, "rgb");
    if (!c) return c.status();
    cv::Mat grey;
    cv::cvtColor(c->image, grey, cv::COLOR_RGB2GRAY);
    out.push_back(std::move(grey));
    std::snprintf(line, sizeof line, "%s: Gray code %d/%d", what.c_str(), i + 1, n + 2);
    person.status(line);
  }
  return out;
}

}  // namespace fabmark::pipeline
