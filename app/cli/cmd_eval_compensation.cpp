// SPDX-License-Identifier: MIT
// `fabmark eval compensation`: the paper's section 4.3 experiment through the
// compensation stage that ships, on the virtual rig, from the rig file that
// calibration on the rig wrote (eval/compensation_eval.hpp is the protocol). This
// file reads the arguments and writes what a person reads: the tables or JSON, the
// error plot, Fig. 12 and the captures.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/error_plot.hpp"
#include "app/cli/json_text.hpp"
#include "app/cli/rig_option.hpp"
#include "app/eval/compensation_eval.hpp"
#include "app/eval/compensation_motion.hpp"
#include "app/image/image_io.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

Status save_rgb(const std::string& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return image::write_image(path, bgr);
}

// The paper's Fig. 12 as one picture: a row per appearance of the target, the
// uncompensated projection, both methods' first iteration and the proposed
// method's last, each cropped to the object and labelled.
class Figure12 {
 public:
  static constexpr int kCellHeight = 300;
  static constexpr int kLabelHeight = 26;

  // Starts a row cropped to `crop` (the object in the camera, with a margin).
  void begin_row(const std::string& name, const cv::Rect& crop) {
    crop_ = crop;
    rows_.push_back({name, {}});
  }
  // Adds a cell to the current row from an RGB camera image.
  void add(const std::string& label, const cv::Mat& rgb) {
    cv::Mat cell;
    const double scale = static_cast<double>(kCellHeight) / crop_.height;
    cv::resize(rgb(crop_), cell, cv::Size(std::max(1, static_cast<int>(crop_.width * scale)), kCellHeight), 0, 0,
               cv::INTER_AREA);
    cv::Mat framed(kCellHeight + kLabelHeight, cell.cols, CV_8UC3, cv::Scalar(255, 255, 255));
    cell.copyTo(framed(cv::Rect(0, kLabelHeight, cell.cols, kCellHeight)));
    cv::putText(framed, rows_.back().first + ": " + label, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    rows_.back().second.push_back(framed);
  }
  // The rows stacked (narrower rows padded white), RGB.
  [[nodiscard]] cv::Mat compose() const {
    std::vector<cv::Mat> lines;
    int width = 0;
    for (const auto& row : rows_) {
      if (row.second.empty()) continue;
      cv::Mat line;
      cv::hconcat(row.second, line);
      width = std::max(width, line.cols);
      lines.push_back(line);
    }
    if (lines.empty()) return {};
    for (auto& line : lines) {
      if (line.cols < width)
        cv::copyMakeBorder(line, line, 0, 0, 0, width - line.cols, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
    }
    cv::Mat figure;
    cv::vconcat(lines, figure);
    return figure;
  }

 private:
  cv::Rect crop_;
  std::vector<std::pair<std::string, std::vector<cv::Mat>>> rows_;
};

// The section 4.3 claims as numbers, per appearance and variant: iteration 1 over
// the previous method's, and iteration 2 over the last iteration, minus 1.
struct Targets {
  std::array<double, eval::kCompensationVariantCount> first_over_previous{};
  std::array<double, eval::kCompensationVariantCount> second_over_last{};
};

int fail(const Status& s) {
  std::fprintf(stderr, "fabmark eval compensation: %s\n", s.c_str());
  return 1;
}

}  // namespace

int cmd_eval_compensation(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "moving-only", "force"});
  if (!args) return fail(args.status());
  const std::set<std::string> known = {"out",  "json",           "distance",    "iterations", "rig",
                                       "seed", "moving-seconds", "moving-only", "force"};
  if (Status s = args->reject_unknown(known); !s) return fail(s);
  const std::string out = args->get("out", "eval_compensation");
  const bool json = args->has("json");
  auto distance = args->number("distance", eval::CompensationEvalOptions{}.distance_mm, 200, 3000);
  auto iterations = args->integer("iterations", 15, 2, 100);
  auto seed = args->integer("seed", 1, 0, 1ll << 40);
  if (!distance) return fail(distance.status());
  if (!iterations) return fail(iterations.status());
  if (!seed) return fail(seed.status());
  // The moving object: per speed and each of two ways of keeping A; 0 skips it.
  auto moving_seconds = args->number("moving-seconds", eval::MotionEvalOptions{}.seconds, 0, 60);
  if (!moving_seconds) return fail(moving_seconds.status());
  if (*moving_seconds > 0 && *moving_seconds < 0.2)
    return fail(Status::error(ErrorCode::invalid_argument,
                              "--moving-seconds %g: at least 0.2 s (a third of it settles unscored), or 0 to skip",
                              *moving_seconds));
  // Before the minute of work, and never over an earlier report unasked.
  if (Status s = prepare_report_folder(out, args->has("force")); !s) return fail(s.prefix("--out: "));

  // What the appliance reads: without --rig, the built-in virtual rig as calibration
  // on the rig measured it (cached), never the world's truth.
  auto rig = appliance_rig_option(*args, true);
  if (!rig) return fail(rig.status());
  eval::CompensationEvalOptions options;
  options.distance_mm = *distance;
  options.iterations = static_cast<int>(*iterations);
  options.seed = static_cast<std::uint64_t>(*seed);
  options.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  // Standing, and moving at 0.1 and 0.25 m/s: A on the surface (the appliance's) and
  // per camera pixel (the paper's, reset where the surface changed).
  const std::vector<double> speeds = {0, 100, 250};
  std::vector<eval::MotionResult> moving;
  if (*moving_seconds > 0) {
    eval::MotionEvalOptions motion;
    motion.distance_mm = *distance;
    motion.seconds = *moving_seconds;
    motion.settle_s = *moving_seconds / 3;
    motion.seed = options.seed;
    motion.log = options.log;
    auto m = eval::evaluate_motion(rig->file, rig->name, speeds, {0, 1}, motion);
    if (!m) return fail(m.status());
    moving = std::move(*m);
  }
  const auto moving_json = [&] {
    // "moving": the appliance's way (A on the surface); "moving_by_memory": both.
    const char* speed_keys[] = {"static", "0.1", "0.25"};
    const auto by_speed = [&](std::size_t way, bool blurred) {
      std::string s = "{";
      for (std::size_t k = 0; k < moving.size(); ++k) {
        char b[64];
        std::snprintf(b, sizeof b, "%s\"%s\": %.3f", k ? ", " : "", speed_keys[k],
                      blurred ? moving[k].error_blurred_target[way] : moving[k].error[way]);
        s += b;
      }
      return s + "}";
    };
    // "moving_blurred_target": against the target blurred as the camera blurs the
    // moving object (eval/compensation_motion.hpp), the appliance's way.
    return "\"moving\": " + by_speed(0, false) + ", \"moving_blurred_target\": " + by_speed(0, true) +
           ", \"moving_by_memory\": {\"surface\": " + by_speed(0, false) +
           ", \"camera_space_reset\": " + by_speed(1, false) + "}";
  };
  const auto print_moving = [&] {
    std::printf(
        "\nmoving on a circle, projector 60 Hz, RGB camera %.0f Hz (exposure %.1f ms, %.0f ms readout), mean error "
        "after %.2f s:\n",
        1 / eval::MotionEvalOptions{}.camera_interval_s, 1e3 * eval::MotionEvalOptions{}.camera_exposure_s,
        1e3 * eval::MotionEvalOptions{}.camera_latency_s, *moving_seconds / 3);
    for (const auto& m : moving)
      std::printf(
          "  %5.0f mm/s | %s %5.2f (blurred target %5.2f) | %s %5.2f | projected pose %.2f mm off, %.0f %% tracked\n",
          m.speed_mm_s, eval::kMemoryWayLabels[0], m.error[0], m.error_blurred_target[0], eval::kMemoryWayLabels[1],
          m.error[1], m.pose_error_mm, 100 * m.tracked_fraction);
    std::printf("target: moving at 0.25 m/s within 1.5x of standing (A on the surface): %.2f vs %.2f -> %s\n",
                moving.back().error[0], moving.front().error[0],
                moving.back().error[0] <= 1.5 * moving.front().error[0] ? "met" : "missed");
    std::printf(
        "        against the target blurred as the camera blurs the moving object: %.2f vs %.2f -> %s\n",
        moving.back().error_blurred_target[0], moving.front().error_blurred_target[0],
        moving.back().error_blurred_target[0] <= 1.5 * moving.front().error_blurred_target[0] ? "met" : "missed");
  };
  if (args->has("moving-only")) {
    if (moving.empty())
      return fail(Status::error(ErrorCode::invalid_argument, "--moving-only with --moving-seconds 0"));
    if (json) {
      std::printf("{\"rig\": \"%s\", %s}\n", json_escape(rig->name).c_str(), moving_json().c_str());
    } else {
      print_moving();
    }
    return 0;
  }
  auto result = eval::evaluate_compensation(rig->file, rig->name, options);
  if (!result) return fail(result.status());
  const eval::CompensationEval& r = *result;
  const int n_iter = r.iterations;
  const auto& variants = eval::kCompensationVariants;
  constexpr std::size_t kVariantCount = eval::kCompensationVariantCount, kCases = eval::kCompensationCases;

  // The pictures: every capture under its name, and Fig. 12.
  Figure12 figure;
  for (const auto& p : r.pictures) {
    const std::string name = markers::to_string(p.appearance);
    figure.begin_row(name, p.crop);
    for (const auto& [label, image] : p.images) {
      figure.add(label, image);
      std::string file;
      if (label == "target") {
        if (&p != &r.pictures.front()) continue;
        file = "target";
      } else if (label == "uncompensated") {
        file = name + "_uncompensated";
      } else {
        const std::size_t comma = label.find(", iteration ");
        char iter[8];
        std::snprintf(iter, sizeof iter, "%02d", std::atoi(label.c_str() + comma + 12));
        file = name + "_" + label.substr(0, comma) + "_iter" + iter;
      }
      if (Status s = save_rgb(out + "/" + file + ".png", image); !s) return fail(s);
    }
  }
  if (Status s = save_rgb(out + "/fig12.png", figure.compose()); !s) return fail(s);

  std::vector<PlotSeries> series;
  for (const auto& c : r.cases) {
    const eval::CompensationVariant& v = variants[c.variant];
    if (c.variant >= kCases && std::string(v.key) != "proposed_eq5") continue;  // both cases and the paper's eq. (5)
    PlotSeries ps{std::string(markers::to_string(c.appearance)) + " " + v.key,
                  {},
                  cv::Scalar(),
                  v.method == compensation::Method::previous,
                  c.variant == 1 ? 3 : (c.variant < kCases ? 2 : 1)};
    for (const auto& it : c.iterations) ps.values.push_back(eval::mean3(it.error));
    ps.colour = c.appearance == markers::Appearance::naive       ? cv::Scalar(40, 40, 220)
                : c.appearance == markers::Appearance::smoothing ? cv::Scalar(40, 160, 40)
                                                                 : cv::Scalar(200, 90, 20);
    series.push_back(ps);
  }
  const cv::Mat plot =
      plot_error_series(series, "Compensation error on the cone (rainbow target)", "mean |C(t) - C|, 0-255 (RGB mean)");
  if (Status s = image::write_image(out + "/error_per_iteration.png", plot); !s) return fail(s);  // drawn in BGR

  std::vector<Targets> targets;
  for (std::size_t a = 0; a + kVariantCount <= r.cases.size(); a += kVariantCount) {
    Targets t;
    const double previous_first = eval::mean3(r.cases[a].iterations.front().error);
    for (std::size_t v = 0; v < kVariantCount; ++v) {
      const auto& it = r.cases[a + v].iterations;
      t.first_over_previous[v] = eval::mean3(it.front().error) / previous_first;
      t.second_over_last[v] = eval::mean3(it[1].error) / eval::mean3(it.back().error) - 1.0;
    }
    targets.push_back(t);
  }

  if (json) {
    const auto metrics = [](const eval::ImageMetrics& m) {
      char b[128];
      std::snprintf(b, sizeof b, "{\"psnr_db\": %.2f, \"ssim\": %.4f, \"delta_e00\": %.3f, \"pixels\": %d}", m.psnr_db,
                    m.ssim, m.delta_e00, m.pixels);
      return std::string(b);
    };
    std::printf(
        "{\"rig\": \"%s\", \"distance_mm\": %.1f, \"calibration_distance_mm\": %.1f, \"iterations\": %d, \"poses\": [",
        json_escape(rig->name).c_str(), r.distance_mm, r.calibration_distance_mm, n_iter);
    for (std::size_t k = 0; k < r.poses.size(); ++k) {
      const auto& p = r.poses[k];
      std::printf("%s{\"appearance\": \"%s\", \"moved\": %s, \"marker_error_mm\": %.4f, \"markers\": %d}",
                  k ? ", " : "", markers::to_string(p.appearance), p.moved ? "true" : "false", p.marker_error_mm,
                  p.markers);
    }
    std::printf("], \"uncompensated\": [");
    for (std::size_t a = 0; a < r.uncompensated.size(); ++a) {
      const auto& e = r.uncompensated[a];
      std::printf("%s{\"appearance\": \"%s\", \"error\": [%.3f, %.3f, %.3f]}", a ? ", " : "",
                  markers::to_string(r.pictures[a].appearance), e[0], e[1], e[2]);
    }
    std::printf("], \"cases\": [");
    auto print_cases = [&](bool ablations) {
      bool first = true;
      for (const auto& c : r.cases) {
        if ((c.variant >= kCases) != ablations) continue;
        const eval::CompensationVariant& v = variants[c.variant];
        std::printf(
            "%s{\"appearance\": \"%s\", \"method\": \"%s\", \"foreshortening\": %s, "
            "\"printed_prior\": %s, \"error_per_iteration\": [",
            first ? "" : ", ", markers::to_string(c.appearance), v.key, v.foreshortening ? "true" : "false",
            v.prior ? "true" : "false");
        first = false;
        for (std::size_t t = 0; t < c.iterations.size(); ++t) {
          const auto& e = c.iterations[t].error;
          std::printf("%s[%.3f, %.3f, %.3f]", t ? ", " : "", e[0], e[1], e[2]);
        }
        std::printf("], \"metrics_per_iteration\": [");
        for (std::size_t t = 0; t < c.iterations.size(); ++t) {
          const auto& it = c.iterations[t];
          std::printf("%s{\"object\": %s, \"markers\": %s, \"rest\": %s}", t ? ", " : "", metrics(it.object).c_str(),
                      metrics(it.markers).c_str(), metrics(it.rest).c_str());
        }
        std::printf("], \"clipped_pixels\": %d}", c.clipped_pixels);
      }
    };
    print_cases(false);
    std::printf("], \"ablations\": [");
    print_cases(true);
    std::printf("], \"targets\": [");
    for (std::size_t a = 0; a < targets.size(); ++a) {
      const auto& t = targets[a];
      std::printf("%s{\"appearance\": \"%s\", \"iteration1_over_previous\": {", a ? ", " : "",
                  markers::to_string(r.cases[kVariantCount * a].appearance));
      for (std::size_t v = 1; v < kVariantCount; ++v)
        std::printf("%s\"%s\": %.3f", v > 1 ? ", " : "", variants[v].key, t.first_over_previous[v]);
      std::printf("}, \"iteration2_over_last_minus_1\": {");
      for (std::size_t v = 0; v < kVariantCount; ++v)
        std::printf("%s\"%s\": %.3f", v ? ", " : "", variants[v].key, t.second_over_last[v]);
      std::printf("}}");
    }
    std::printf("], \"after_move\": [");
    const char* names[eval::kMemoryWays] = {"surface", "camera_space_reset", "model_space_atlas",
                                            "camera_space_no_reset"};
    for (std::size_t a = 0; a < r.moves.size(); ++a) {
      const auto& mv = r.moves[a];
      std::printf("%s{\"appearance\": \"%s\", \"method\": \"proposed\"", a ? ", " : "",
                  markers::to_string(mv.appearance));
      for (std::size_t w = 0; w < eval::kMemoryWays; ++w) {
        std::printf(", \"%s\": [", names[w]);
        for (std::size_t t = 0; t < mv.after[w].size(); ++t) std::printf("%s%.3f", t ? ", " : "", mv.after[w][t]);
        std::printf("]");
      }
      std::printf("}");
    }
    std::printf("]");
    if (!moving.empty()) std::printf(", %s", moving_json().c_str());
    std::printf("}\n");
    return 0;
  }
  std::printf("rig: %s\n", rig->name.c_str());
  std::printf(
      "mean |C(t) - C| per channel (R G B, 0-255) over the projected surface, against the target at the true pose; "
      "cone at %.0f mm, calibration at %.0f mm\n",
      r.distance_mm, r.calibration_distance_mm);
  std::printf("poses the stage was given (mean marker error against the truth):");
  for (const auto& p : r.poses)
    std::printf(" %s%s %.3f mm", markers::to_string(p.appearance), p.moved ? " (moved)" : "", p.marker_error_mm);
  std::printf(
      "\nproposed = eq. (5) x foreshortening, A(0) from the printed layout; ablations: proposed_eq5 = eq. (5) alone, "
      "proposed_eq5_cos = without the prior, previous_prior = eq. (3) with the prior\n");
  std::printf("%-4s", "it");
  for (const auto& c : r.cases) std::printf(" | %-9s %-16s", markers::to_string(c.appearance), variants[c.variant].key);
  std::printf("\n");
  for (int t = 0; t < n_iter; ++t) {
    std::printf("%-4d", t + 1);
    for (const auto& c : r.cases) {
      const auto& e = c.iterations[static_cast<std::size_t>(t)].error;
      std::printf(" | %5.1f %5.1f %5.1f         ", e[0], e[1], e[2]);
    }
    std::printf("\n");
  }
  std::printf("\ntargets: iteration 1 over the previous method's (<= 0.5); iteration 2 over iteration %d (<= +10%%)\n",
              n_iter);
  char last_label[32];
  std::snprintf(last_label, sizeof last_label, "it2/it%d-1", n_iter);
  std::printf("%-10s %-18s %12s %12s %22s\n", "appearance", "method", "it1/previous", last_label,
              "last: PSNR SSIM dE00");
  for (std::size_t a = 0; a < targets.size(); ++a) {
    const auto& t = targets[a];
    for (std::size_t v = 0; v < kVariantCount; ++v) {
      char ratio[32] = "-";
      if (v > 0) std::snprintf(ratio, sizeof ratio, "%.2f", t.first_over_previous[v]);
      const auto& last = r.cases[kVariantCount * a + v].iterations.back().object;
      std::printf("%-10s %-18s %12s %+11.1f%% %8.1f %6.3f %6.2f\n",
                  markers::to_string(r.cases[kVariantCount * a].appearance), variants[v].key, ratio,
                  100 * t.second_over_last[v], last.psnr_db, last.ssim, last.delta_e00);
    }
  }
  std::printf("\nafter a move (6 deg about the axis, 4 mm sideways), proposed, mean error of iterations 1..5:\n");
  for (const auto& mv : r.moves) {
    std::printf("%-9s", markers::to_string(mv.appearance));
    for (std::size_t w = 0; w < eval::kMemoryWays; ++w) {
      std::printf(" | %s", eval::kMemoryWayLabels[w]);
      for (double e : mv.after[w]) std::printf(" %5.2f", e);
    }
    std::printf("\n");
  }
  if (!moving.empty()) print_moving();
  std::printf("wrote %s/{fig12,target,error_per_iteration,*_uncompensated,*_iter01,*_iter%02d}.png\n", out.c_str(),
              n_iter);
  return 0;
}

}  // namespace fabmark::cli
