// SPDX-License-Identifier: MIT
// Step 1 of the calibration on the rig: the three cameras (rig_calibration.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "app/calibration/bundle.hpp"
#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/residual_overlay.hpp"
#include "app/calibration/stereo_calibration.hpp"
#include "app/image/image_io.hpp"
#include "app/pipeline/rig_calibration.hpp"
#include "app/pipeline/rig_calibration_common.hpp"

namespace fabmark::pipeline {
namespace {

using calibration::BoardCorners;

struct KeptView {
  BoardCorners left, right, rgb;  // empty where that camera did not find the board
  std::array<cv::Mat, 3> images;  // the frames (kept for the first view only: the report shows them)
};

// Which of the 4 x 4 image cells the kept corners reached.
struct Coverage {
  std::array<bool, 16> cells{};
  void add(const BoardCorners& c, int w, int h) {
    for (const auto& p : c) {
      const int cx = std::clamp(static_cast<int>(4 * p.x() / w), 0, 3),
                cy = std::clamp(static_cast<int>(4 * p.y() / h), 0, 3);
      cells[static_cast<std::size_t>(cy * 4 + cx)] = true;
    }
  }
  [[nodiscard]] double fraction() const {
    return static_cast<double>(std::count(cells.begin(), cells.end(), true)) / 16.0;
  }
};

// Which way the board leans in the image, from the foreshortening of its outer
// edges (no intrinsics needed): a side nearer the camera looks longer. Bit 0/1:
// left/right edge longer, bit 2/3: top/bottom edge longer, by more than 6 % (a
// tilt of about 15 degrees at these distances).
int lean(const BoardCorners& c, calibration::BoardSize b) {
  const int w = b.columns, h = b.rows;
  const double left = (c[static_cast<std::size_t>(w * (h - 1))] - c[0]).norm();
  const double right = (c[static_cast<std::size_t>(w * h - 1)] - c[static_cast<std::size_t>(w - 1)]).norm();
  const double top = (c[static_cast<std::size_t>(w - 1)] - c[0]).norm();
  const double bottom = (c[static_cast<std::size_t>(w * h - 1)] - c[static_cast<std::size_t>(w * (h - 1))]).norm();
  int bits = 0;
  if (left > 1.06 * right) bits |= 1;
  if (right > 1.06 * left) bits |= 2;
  if (top > 1.06 * bottom) bits |= 4;
  if (bottom > 1.06 * top) bits |= 8;
  return bits;
}

constexpr const char* kCameraNames[] = {"ir_left", "ir_right", "rgb"};

cv::Mat coverage_picture(const std::vector<KeptView>& views, int which, int w, int h, const Coverage& coverage) {
  cv::Mat out(h, w, CV_8UC3, cv::Scalar(24, 24, 24));
  for (int k = 0; k < 16; ++k) {
    if (!coverage.cells[static_cast<std::size_t>(k)]) continue;
    cv::rectangle(out, cv::Rect((k % 4) * w / 4, (k / 4) * h / 4, w / 4, h / 4), cv::Scalar(30, 70, 30), cv::FILLED);
  }
  for (int k = 1; k < 4; ++k) {
    cv::line(out, {k * w / 4, 0}, {k * w / 4, h}, cv::Scalar(90, 90, 90));
    cv::line(out, {0, k * h / 4}, {w, k * h / 4}, cv::Scalar(90, 90, 90));
  }
  for (std::size_t v = 0; v < views.size(); ++v) {
    const BoardCorners& c = which == 0 ? views[v].left : which == 1 ? views[v].right : views[v].rgb;
    const cv::Scalar colour(80 + 150 * ((v * 7) % 5) / 4, 255 - 120 * ((v * 3) % 4) / 3, 120 + 135 * (v % 3) / 2);
    for (const auto& p : c)
      cv::circle(out, cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())), 3, colour, cv::FILLED);
  }
  return out;
}

// Residuals of every kept corner, 100 x magnified, on the image plane.
cv::Mat residual_picture(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& residuals, int w, int h) {
  cv::Mat out(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (const auto& [p, e] : residuals) {
    const cv::Point a(static_cast<int>(p.x()), static_cast<int>(p.y()));
    const cv::Point b(static_cast<int>(p.x() + 100 * e.x()), static_cast<int>(p.y() + 100 * e.y()));
    cv::line(out, a, b, cv::Scalar(0, 0, 200), 1, cv::LINE_AA);
    cv::circle(out, a, 2, cv::Scalar(0, 140, 0), cv::FILLED);
  }
  cv::putText(out, "corner residuals x100", {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(0, 0, 0), 2);
  return out;
}

}  // namespace

Result<CamerasResult> calibrate_cameras_on_rig(const hal::Rig& rig, CalibrationOperator& person,
                                               const RigCalibrationOptions& options) {
  if (!rig.ir_left || !rig.ir_right || !rig.rgb || !rig.ir || !rig.out)
    return Status::error(ErrorCode::invalid_argument,
                         "calibrate rig: the rig needs both IR cameras, the RGB camera, "
                         "the strobe and the projector");
  const calibration::BoardSize board = options.board;
  const hal::CameraMode ml = rig.ir_left->mode(), mr = rig.ir_right->mode(), mc = rig.rgb->mode();
  FABMARK_TRY(rig.ir_left->start());
  FABMARK_TRY(rig.ir_right->start());
  FABMARK_TRY(rig.rgb->start());
  // The projector lights the board for the RGB camera (it is the rig's lamp).
  auto lit = show_uniform(*rig.out, {160, 160, 160});
  if (!lit) return lit.status();
  char line[256];
  std::snprintf(line, sizeof line,
                "hold the %dx%d chessboard in view of the cameras; pause at each pose, tilt it left, right, up and "
                "down, and reach the corners of the images",
                board.columns, board.rows);
  person.cue(CalibrationCue::show_board, 0, line);

  std::vector<KeptView> kept;
  Coverage cov_left, cov_right, cov_rgb;
  int leans = 0;
  BoardCorners previous, last_kept;
  CamerasResult result;
  const calibration::DetectorOptions detector;
  const auto enough = [&] {
    const int pairs =
        static_cast<int>(std::count_if(kept.begin(), kept.end(), [](const KeptView& v) { return !v.right.empty(); }));
    const int tilt_dirs = __builtin_popcount(static_cast<unsigned>(leans));
    const bool covered = cov_left.fraction() >= options.min_coverage && cov_right.fraction() >= options.min_coverage;
    return pairs >= options.views && (covered || pairs >= 2 * options.views) && tilt_dirs >= 3;
  };
  const hal::StrobePulse pulse;
  // The fewest views the step can calibrate from (Zhang per camera and the pair).
  constexpr int kFewestPairs = 4;
  bool asked_to_stop = false;
  for (; result.frames < options.max_frames && !enough(); ++result.frames) {
    if (person.cancelled()) return calibration_cancelled("cameras");
    asked_to_stop = asked_to_stop || person.enough_views();
    if (asked_to_stop && static_cast<int>(kept.size()) >= kFewestPairs) break;
    FABMARK_TRY(rig.ir->arm(pulse));
    auto left = grab(*rig.ir_left, 0, false, "ir_left");
    if (!left) return left.status();
    auto found = calibration::find_chessboard(left->image, board, detector, "ir_left");
    const int pairs =
        static_cast<int>(std::count_if(kept.begin(), kept.end(), [](const KeptView& v) { return !v.right.empty(); }));
    std::snprintf(
        line, sizeof line,
        "frame %4d  kept %2d/%d (rgb %2d)  coverage left %3.0f%% right %3.0f%% rgb %3.0f%%  tilts %d/4  %s%s",
        result.frames, pairs, options.views,
        static_cast<int>(std::count_if(kept.begin(), kept.end(), [](const KeptView& v) { return !v.rgb.empty(); })),
        100 * cov_left.fraction(), 100 * cov_right.fraction(), 100 * cov_rgb.fraction(),
        __builtin_popcount(static_cast<unsigned>(leans)), found ? "board found" : "no board in ir_left",
        asked_to_stop ? "  (stopping at 4 views)" : "");
    person.status(line);
    if (!found) {
      previous.clear();
      continue;
    }
    const bool still = !previous.empty() && corner_motion_px(previous, *found) < options.stillness_px;
    const bool moved = last_kept.empty() || corner_motion_px(last_kept, *found) > options.new_view_px;
    previous = *found;
    if (!still || !moved) continue;
    KeptView v;
    v.left = *found;
    auto right = grab(*rig.ir_right, left->exposure_start_ns, false, "ir_right");
    if (!right) return right.status();
    if (auto r = calibration::find_chessboard(right->image, board, detector, "ir_right")) v.right = std::move(*r);
    auto colour = grab(*rig.rgb, left->exposure_start_ns, true, "rgb");
    if (!colour) return colour.status();
    if (auto c = calibration::find_chessboard(colour->image, board, detector, "rgb")) v.rgb = std::move(*c);
    if (v.right.empty()) continue;  // the pair's views are what the step counts
    cov_left.add(v.left, ml.width, ml.height);
    cov_right.add(v.right, mr.width, mr.height);
    if (!v.rgb.empty()) cov_rgb.add(v.rgb, mc.width, mc.height);
    leans |= lean(v.left, board);
    last_kept = v.left;
    if (kept.empty()) v.images = {left->image, right->image, colour->image};
    kept.push_back(std::move(v));
    if (!options.report_dir.empty()) {
      // What is still missing, for the person to look at while they move the board.
      const std::array<const Coverage*, 3> so_far = {&cov_left, &cov_right, &cov_rgb};
      const std::array<hal::CameraMode, 3> mode_of = {ml, mr, mc};
      std::array<cv::Mat, 3> tiles;
      for (int c = 0; c < 3; ++c) {
        const auto& m = mode_of[static_cast<std::size_t>(c)];
        const cv::Mat picture = coverage_picture(kept, c, m.width, m.height, *so_far[static_cast<std::size_t>(c)]);
        const double scale = 320.0 / picture.rows;
        cv::Mat& tile = tiles[static_cast<std::size_t>(c)];
        cv::resize(picture, tile, cv::Size(static_cast<int>(std::lround(picture.cols * scale)), 320), 0, 0,
                   cv::INTER_AREA);
        char label[64];
        std::snprintf(label, sizeof label, "%s: %.0f%% of the image", kCameraNames[c],
                      100 * so_far[static_cast<std::size_t>(c)]->fraction());
        cv::putText(tile, label, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      }
      cv::Mat live;
      cv::hconcat(tiles.data(), tiles.size(), live);
      FABMARK_TRY(image::write_image(options.report_dir + "/coverage_live.png", live));
    }
  }
  const int pairs = static_cast<int>(kept.size());
  const auto corners_of = [&](std::size_t v, int cam) -> const BoardCorners& {
    return cam == 0 ? kept[v].left : cam == 1 ? kept[v].right : kept[v].rgb;
  };
  // use[cam][view]: the view's corners enter that camera's fits.
  std::array<std::vector<bool>, 3> use;
  for (int cam = 0; cam < 3; ++cam) {
    for (std::size_t v = 0; v < kept.size(); ++v)
      use[static_cast<std::size_t>(cam)].push_back(!corners_of(v, cam).empty());
  }
  const auto count_used = [&](int cam) {
    return static_cast<int>(
        std::count(use[static_cast<std::size_t>(cam)].begin(), use[static_cast<std::size_t>(cam)].end(), true));
  };
  if (pairs < 4)
    return Status::error(ErrorCode::not_found,
                         "cameras: the board was found by both IR cameras, still, in only %d views after %d frames (4 "
                         "needed): hold the whole %dx%d board in both IR views and pause at each pose",
                         pairs, result.frames, board.columns, board.rows);
  if (count_used(2) < 3)
    return Status::error(ErrorCode::not_found,
                         "cameras: the RGB camera found the board in only %d of %d views (3 needed): hold it where "
                         "the RGB camera (and so the projector) sees it, lit by the projector",
                         count_used(2), pairs);
  person.status("cameras: Zhang per camera, then the joint refinement of the three");
  const double sq = options.square_mm;
  const std::array<hal::CameraMode, 3> modes = {ml, mr, mc};
  // Zhang per camera; a view fitting far worse than the others (3 x the median
  // view RMS: a corner biased at the edge of the projector's light, a board that
  // moved between the cameras' exposures) is left out and the camera refitted.
  std::array<calibration::CameraCalibration, 3> zhang;
  for (int cam = 0; cam < 3; ++cam) {
    auto& u = use[static_cast<std::size_t>(cam)];
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<BoardCorners> views;
      std::vector<std::size_t> index;
      for (std::size_t v = 0; v < kept.size(); ++v) {
        if (!u[v]) continue;
        views.push_back(corners_of(v, cam));
        index.push_back(v);
      }
      const auto& m = modes[static_cast<std::size_t>(cam)];
      auto z = calibration::calibrate_camera(views, board, sq, m.width, m.height);
      if (!z) return Status(z.status()).prefix("cameras: %s: ", kCameraNames[cam]);
      zhang[static_cast<std::size_t>(cam)] = std::move(*z);
      std::vector<double> rms;
      for (const auto& f : zhang[static_cast<std::size_t>(cam)].views) rms.push_back(f.rms);
      std::vector<double> sorted = rms;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
      const double limit = 3 * sorted[sorted.size() / 2];
      int dropped = 0;
      for (std::size_t k = 0; k < rms.size(); ++k) {
        if (rms[k] > limit && static_cast<int>(views.size()) - dropped > 4) {
          u[index[k]] = false;
          ++dropped;
        }
      }
      if (dropped == 0 || pass == 1) break;
    }
  }
  std::vector<calibration::StereoView> lr, lc;
  for (std::size_t v = 0; v < kept.size(); ++v) {
    if (use[0][v] && use[1][v]) lr.push_back({kept[v].left, kept[v].right});
    if (use[0][v] && use[2][v]) lc.push_back({kept[v].left, kept[v].rgb});
  }
  auto slr = calibration::calibrate_stereo(zhang[0].camera, zhang[1].camera, lr, board, sq,
                                           calibration::StereoIntrinsics::fixed);
  if (!slr) return Status(slr.status()).prefix("cameras: IR pair: ");
  auto slc = calibration::calibrate_stereo(zhang[0].camera, zhang[2].camera, lc, board, sq,
                                           calibration::StereoIntrinsics::fixed);
  if (!slc) return Status(slc.status()).prefix("cameras: IR-left/RGB: ");
  // Board poses in IR-left for every kept view: IR-left's Zhang fit where it was
  // used, else carried from IR-right's through the pair.
  std::vector<geometry::RigidTransform> board_to_left(kept.size());
  {
    std::size_t k0 = 0, k1 = 0;
    for (std::size_t v = 0; v < kept.size(); ++v) {
      if (use[0][v]) {
        board_to_left[v] = zhang[0].views[k0++].board_to_camera;
        if (use[1][v]) ++k1;
      } else if (use[1][v]) {
        board_to_left[v] = slr->pair.right_from_left.inverse() * zhang[1].views[k1++].board_to_camera;
      }
    }
  }

  // One refinement of all three: every corner any camera saw, through the board's
  // pose in IR-left and each camera's pose relative to IR-left.
  calibration::BundleProblem problem;
  problem.cameras = {zhang[0].camera, zhang[1].camera, zhang[2].camera};
  problem.camera_fixed = {false, false, false};
  const auto points = calibration::board_points(board, sq);
  for (std::size_t v = 0; v < kept.size(); ++v) problem.poses.push_back(board_to_left[v]);
  const int rig_right = static_cast<int>(problem.poses.size());
  problem.poses.push_back(slr->pair.right_from_left);
  problem.poses.push_back(slc->pair.right_from_left);
  for (std::size_t v = 0; v < kept.size(); ++v) {
    if (!use[0][v] && !use[1][v]) continue;  // no IR camera fixes the board's pose
    for (int cam = 0; cam < 3; ++cam) {
      if (!use[static_cast<std::size_t>(cam)][v]) continue;
      const BoardCorners& c = corners_of(v, cam);
      for (std::size_t k = 0; k < c.size(); ++k) {
        problem.observations.push_back(
            {cam, static_cast<int>(v), cam == 0 ? -1 : rig_right + cam - 1, points[k], c[k]});
      }
    }
  }
  auto report = calibration::refine_bundle(problem, {});
  if (!report) return Status(report.status()).prefix("cameras: joint refinement: ");
  std::array<double, 3> sum{};
  std::array<int, 3> count{};
  std::array<std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>, 3> residuals;
  for (const auto& o : problem.observations) {
    const auto e = calibration::reprojection_residual(problem, o);
    if (!e) continue;
    sum[static_cast<std::size_t>(o.camera)] += e->squaredNorm();
    count[static_cast<std::size_t>(o.camera)] += 1;
    residuals[static_cast<std::size_t>(o.camera)].push_back({o.pixel, *e});
  }
  const std::array<const Coverage*, 3> coverage = {&cov_left, &cov_right, &cov_rgb};
  const std::array<int, 3> views = {count_used(0), count_used(1), count_used(2)};
  std::array<CameraResult*, 3> out = {&result.ir_left, &result.ir_right, &result.rgb};
  for (std::size_t c = 0; c < 3; ++c) {
    out[c]->camera = problem.cameras[c];
    out[c]->rms_px = count[c] ? std::sqrt(sum[c] / count[c]) : 0;
    out[c]->zhang_rms_px = zhang[c].rms;
    out[c]->views = views[c];
    out[c]->coverage = coverage[c]->fraction();
  }
  result.ir_right.from_ir_left = problem.poses[static_cast<std::size_t>(rig_right)];
  result.rgb.from_ir_left = problem.poses[static_cast<std::size_t>(rig_right) + 1];
  result.joint_rms_px = report->final_rms;
  result.stereo_rms_px = slr->rms;
  result.tilt_directions = __builtin_popcount(static_cast<unsigned>(leans));
  if (!options.report_dir.empty()) {
    for (int c = 0; c < 3; ++c) {
      const auto& m = modes[static_cast<std::size_t>(c)];
      const std::string base = options.report_dir + "/" + kCameraNames[c];
      FABMARK_TRY(image::write_image(base + "_coverage.png", coverage_picture(kept, c, m.width, m.height,
                                                                              *coverage[static_cast<std::size_t>(c)])));
      const KeptView& first = kept.front();
      const BoardCorners& corners = c == 0 ? first.left : c == 1 ? first.right : first.rgb;
      if (!corners.empty()) {
        cv::Mat shown;
        if (first.images[static_cast<std::size_t>(c)].channels() == 3)
          cv::cvtColor(first.images[static_cast<std::size_t>(c)], shown, cv::COLOR_RGB2BGR);
        else
          shown = first.images[static_cast<std::size_t>(c)];
        FABMARK_TRY(
            image::write_image(base + "_view1.png", calibration::draw_residuals(shown, board, corners, {}, {})));
      }
      FABMARK_TRY(image::write_image(base + "_residuals.png",
                                     residual_picture(residuals[static_cast<std::size_t>(c)], m.width, m.height)));
    }
  }
  return result;
}

}  // namespace fabmark::pipeline
