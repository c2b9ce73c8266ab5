// SPDX-License-Identifier: MIT
// `fabmark eval compensation`: the paper's section 4.3 experiment on the virtual
// rig. The cone (17-marker test layout) with each marker appearance is compensated
// towards a rainbow target, and the error per channel over the projected surface
// is reported for iterations 1..N, with a plot and Fig. 12-like images.
//
// Two cases per appearance, as the paper compares them:
//   previous  Fujii et al., eqs. (3), (4), A(0) = 1;
//   proposed  what the appliance runs: eq. (5)'s distance term, the Lambertian
//             foreshortening from the same model and pose (the paper assumes a
//             Lambertian surface; eq. (5) leaves cos(theta) for A to learn), and
//             A(0) from the printed reflectance (the layout and appearance the
//             appliance printed, so the loop need not discover its own markers).
// and three ablations that take the proposed method apart: eq. (5) alone (the
// paper's formula exactly), eq. (5) with the foreshortening but A(0) = 1, and the
// previous method with the printed prior.
//
// Calibration is run as on the appliance: Gray code and the five uniform
// projections on a white plane at the calibration distance d; the cone stands
// nearer (default 700 mm vs 1000 mm), which is where the distance term earns its
// first iteration. A second experiment moves the object after convergence and
// compares A kept per camera pixel (reset where the surface changed) with A kept in
// model space.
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
#include "app/cli/rig_option.hpp"
#include "app/cli/virtual_calibration.hpp"
#include "app/compensation/calibration_files.hpp"
#include "app/compensation/compensator.hpp"
#include "app/compensation/gray_code.hpp"
#include "app/compensation/target_appearance.hpp"
#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "app/sim/default_scene.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/virtual_rig.hpp"

namespace fabmark::cli {
namespace {

using compensation::Method;
using Rgb = std::array<double, 3>;

// The printed object's base colour (white PLA, slightly warm): A = albedo x base.
const Eigen::Vector3f kBaseColour(0.95f, 0.93f, 0.90f);

// The cone standing upright, seen from the side, its middle `distance` mm in front
// of the RGB camera, turned `spin` radians about its axis and shifted `shift_mm`
// sideways (the move experiment). Model z (the axis) points up in the image.
geometry::RigidTransform cone_pose(const rig::VirtualWorld& rig, double distance, double spin, double shift_mm) {
  Eigen::Matrix3d up;
  up << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // model x -> x, y -> z (away), z -> -y (up)
  const Eigen::Matrix3d tilt =
      geometry::rotation_from_axis_angle(Eigen::Vector3d(0.2, 0, 0));  // look down on it a little
  const Eigen::Matrix3d R = tilt * up * geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, spin));
  geometry::RigidTransform model_to_rgb{R, Eigen::Vector3d(shift_mm, 0, distance) - R * Eigen::Vector3d(0, 0, 50)};
  return rig.rgb_from_left.inverse() * model_to_rgb;
}

compensation::ModelView view_of(const sim::SurfaceBuffer& s) {
  return {s.width, s.height, s.triangle, s.distance, s.point_model, s.normal_cam};
}

// Mean |capture - target| per channel (0-255) over the projected surface.
Rgb surface_error(const cv::Mat& capture, const cv::Mat& target, const sim::SurfaceBuffer& s,
                  const compensation::PixelMap& map) {
  Rgb sum{0, 0, 0};
  std::size_t n = 0;
  for (std::size_t i = 0; i < map.projector_of_camera.size(); ++i) {
    if (!s.covered(i) || map.projector_of_camera[i] < 0) continue;
    const auto* c = capture.ptr<std::uint8_t>() + 3 * i;
    const auto* t = target.ptr<std::uint8_t>() + 3 * i;
    for (int k = 0; k < 3; ++k) sum[static_cast<std::size_t>(k)] += std::abs(static_cast<int>(c[k]) - t[k]);
    ++n;
  }
  for (auto& v : sum) v /= static_cast<double>(std::max<std::size_t>(n, 1));
  return sum;
}

double mean3(const Rgb& e) { return (e[0] + e[1] + e[2]) / 3.0; }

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

  // Starts a row: the crop is the object's bounds in the camera, with a margin.
  void begin_row(const std::string& name, const sim::SurfaceBuffer& s) {
    constexpr int kMargin = 12;
    const int x0 = std::max(0, s.roi_x0 - kMargin), y0 = std::max(0, s.roi_y0 - kMargin);
    const int x1 = std::min(s.width, s.roi_x1 + kMargin), y1 = std::min(s.height, s.roi_y1 + kMargin);
    crop_ = x1 > x0 && y1 > y0 ? cv::Rect(x0, y0, x1 - x0, y1 - y0) : cv::Rect(0, 0, s.width, s.height);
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

// What one frame of the loop needs from the model at a pose.
struct ModelInputs {
  cv::Mat target, distance, keys, cos_incidence;
  cv::Rect roi;
  std::vector<compensation::ColumnSpan> rows;
  // The printed reflectance relative to the base colour: what the appliance renders
  // from its own model of the print (the layout and the appearance's nominal
  // optics, as pipeline::CompensationStage does). The virtual rig prints with the
  // same nominal optics, so its render of the object carries the same numbers.
  cv::Mat prior;
};

// `prior_contrast` scales how much darker than the base the prior says the print
// is (1: the nominal print; 0.5: the appliance believes the markers half as dark
// as printed), to measure what a wrong belief costs.
ModelInputs model_inputs(const sim::SurfaceBuffer& s, const rig::VirtualWorld& rig, const compensation::PixelMap& map,
                         double prior_contrast) {
  ModelInputs m;
  compensation::RainbowTexture rainbow;
  compensation::SurfaceKeying keying{Eigen::Vector3f::Constant(-128.f), 0.25f};
  (void)compensation::render_target(view_of(s), rig.rgb, rainbow, keying, m.target, m.distance, m.keys);
  (void)compensation::render_foreshortening(view_of(s), rig.rgb, m.cos_incidence);
  m.rows.resize(static_cast<std::size_t>(map.projector_height));
  m.roi = compensation::surface_roi(m.distance, map.projector_of_camera, map.projector_width, m.rows);
  m.prior.create(s.height, s.width, CV_32F);
  auto* prior = m.prior.ptr<float>();
  for (std::size_t i = 0; i < s.albedo_visible.size(); ++i)
    prior[i] = std::max(0.f, 1.f - static_cast<float>(prior_contrast) * (1.f - s.albedo_visible[i]));
  return m;
}

struct Loop {
  sim::RgbCapture& camera;
  compensation::Compensator& comp;
  const compensation::PixelMap& map;
  cv::Mat projector, capture;
  int clipped = 0;

  // One iteration at the given surface: compensate from the last capture, project,
  // capture. `prior`: A(0) from the printed reflectance.
  Status iterate(const sim::SurfaceBuffer& s, const ModelInputs& m, bool first, bool prior, Rgb& error) {
    compensation::StepStats stats;
    FABMARK_TRY(comp.step({first ? cv::Mat() : capture, m.target, m.distance, m.keys, m.roi, m.cos_incidence, m.rows,
                           prior ? m.prior : cv::Mat()},
                          projector, stats));
    sim::RgbCaptureStats cs;
    FABMARK_TRY(camera.capture(s, kBaseColour, projector, capture, cs));
    clipped = cs.clipped_pixels;
    error = surface_error(capture, m.target, s, map);
    return Status::ok();
  }
};

// One way to compensate: the method and the additions beyond eq. (5).
struct Variant {
  const char* key;  // JSON "method" and the label in tables and file names
  Method method;
  bool foreshortening;  // the model's cos(theta) divided out too
  bool prior;           // A(0) from the printed reflectance
};
// The two cases the issue and the paper compare, then the ablations.
constexpr Variant kVariants[] = {
    {"previous", Method::previous, false, false},      {"proposed", Method::proposed, true, true},
    {"proposed_eq5", Method::proposed, false, false},  {"proposed_eq5_cos", Method::proposed, true, false},
    {"previous_prior", Method::previous, false, true},
};
constexpr std::size_t kCases = 2;  // kVariants[0, kCases) are the "cases"; the rest "ablations"
constexpr std::size_t kVariantCount = std::size(kVariants);

compensation::CompensatorOptions options_of(const Variant& v) {
  compensation::CompensatorOptions o;
  o.method = v.method;
  o.foreshortening = v.foreshortening;
  return o;
}

struct Case {
  markers::Appearance appearance;
  std::size_t variant;  // index into kVariants
  std::vector<Rgb> errors;
};

// The move experiment: converge at the first pose, then turn the cone 6 degrees
// about its axis and shift it 4 mm sideways; the error of the first five iterations
// after the move, for three ways of keeping A: per camera pixel, reset where the
// surface key changed; in model space (the atlas); per camera pixel, never reset.
struct Move {
  markers::Appearance appearance;
  std::array<std::vector<double>, 3> after;  // reset, atlas, no reset
};

Status run_move(const rig::VirtualWorld& rig, const geometry::TriangleMesh& cone, const markers::MarkerLayout& layout,
                markers::Appearance appearance, double distance, int n_iter, const sim::SurfaceBuffer& surface_a,
                const ModelInputs& ma, const Variant& variant, double prior_contrast, Loop& loop,
                compensation::ReflectanceAtlas& atlas, Move& out) {
  sim::VirtualRig moved(rig, sim::SceneObject(cone, layout, appearance));
  moved.set_pose(cone_pose(rig, distance, 6.0 * M_PI / 180.0, 4.0));
  const sim::SurfaceBuffer surface_b = moved.surface(sim::CameraId::rgb);
  const ModelInputs mb = model_inputs(surface_b, rig, loop.map, prior_contrast);
  for (std::size_t way = 0; way < 3; ++way) {
    loop.comp.reset();
    atlas.clear();
    loop.comp.set_atlas(way == 1 ? &atlas : nullptr);
    ModelInputs a = ma, b = mb;
    if (way == 2) a.keys = b.keys = cv::Mat();  // A stays with the camera pixel, never reset
    Rgb e;
    for (int t = 0; t < n_iter; ++t) FABMARK_TRY(loop.iterate(surface_a, a, t == 0, variant.prior, e));
    for (int t = 0; t < 5; ++t) {
      FABMARK_TRY(loop.iterate(surface_b, b, false, variant.prior, e));
      out.after[way].push_back(mean3(e));
    }
  }
  loop.comp.set_atlas(nullptr);
  return Status::ok();
}

// The section 4.3 claims as numbers, per appearance and variant: iteration 1 over
// the previous method's, and iteration 2 over the last iteration, minus 1.
struct Targets {
  std::array<double, kVariantCount> first_over_previous{};
  std::array<double, kVariantCount> second_over_last{};
};

int fail(const Status& s) {
  std::fprintf(stderr, "fabmark eval compensation: %s\n", s.c_str());
  return 1;
}

}  // namespace

int cmd_eval_compensation(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json"});
  if (!args) return fail(args.status());
  const std::set<std::string> known = {"out", "json", "distance", "iterations", "rig", "seed", "prior-contrast"};
  if (Status s = args->reject_unknown(known); !s) return fail(s);
  const std::string out = args->get("out", "eval_compensation");
  const bool json = args->has("json");
  auto distance = args->number("distance", 700, 200, 3000);
  auto iterations = args->integer("iterations", 15, 2, 100);
  auto seed = args->integer("seed", 1, 0, 1ll << 40);
  auto prior_contrast = args->number("prior-contrast", 1, 0, 3);
  if (!prior_contrast) return fail(prior_contrast.status());
  if (!distance) return fail(distance.status());
  if (!iterations) return fail(iterations.status());
  if (!seed) return fail(seed.status());
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return fail(Status::error(ErrorCode::io_error, "--out %s: %s", out.c_str(), ec.message().c_str()));

  auto world = virtual_world_option(*args);
  if (!world) return fail(world.status());
  const rig::VirtualWorld rig = *world;
  auto camera = sim::RgbCapture::create(rig, static_cast<std::uint64_t>(*seed));
  if (!camera) return fail(camera.status());
  auto cal = calibrate(rig, *camera, out);
  if (!cal) return fail(cal.status());
  auto comp = compensation::Compensator::create(cal->map, cal->mixing, compensation::CompensatorOptions{});
  if (!comp) return fail(comp.status());
  compensation::ReflectanceAtlas atlas(21);

  Loop loop{*camera, *comp, cal->map, cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3),
            cv::Mat(rig.rgb.height, rig.rgb.width, CV_8UC3)};
  const auto cone = geometry::make_cone();
  const auto layout = sim::cone_test_layout(cone);
  const int n_iter = static_cast<int>(*iterations);
  std::vector<Case> cases;  // kVariantCount per appearance, in kVariants order
  std::vector<PlotSeries> series;
  std::vector<Move> move_results;
  Figure12 figure;
  bool wrote_target = false;
  for (const auto appearance :
       {markers::Appearance::naive, markers::Appearance::smoothing, markers::Appearance::covering}) {
    sim::VirtualRig vr(rig, sim::SceneObject(cone, layout, appearance));
    vr.set_pose(cone_pose(rig, *distance, 0, 0));
    const sim::SurfaceBuffer surface = vr.surface(sim::CameraId::rgb);
    const ModelInputs m = model_inputs(surface, rig, cal->map, *prior_contrast);
    const std::string name = markers::to_string(appearance);
    if (!wrote_target) {
      if (Status s = save_rgb(out + "/target.png", m.target); !s) return fail(s);
      wrote_target = true;
    }
    // Uncompensated: the target itself projected.
    for (std::size_t j = 0; j < cal->map.camera_of_projector.size(); ++j) {
      const std::int32_t c = cal->map.camera_of_projector[j];
      auto* o = loop.projector.ptr<std::uint8_t>() + 3 * j;
      for (int k = 0; k < 3; ++k)
        o[k] = c < 0 ? 0 : m.target.ptr<std::uint8_t>()[3 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)];
    }
    sim::RgbCaptureStats cs;
    if (Status s = camera->capture(surface, kBaseColour, loop.projector, loop.capture, cs); !s) return fail(s);
    if (Status s = save_rgb(out + "/" + name + "_uncompensated.png", loop.capture); !s) return fail(s);
    figure.begin_row(name, surface);
    figure.add("target", m.target);
    figure.add("uncompensated", loop.capture);
    const Rgb raw = surface_error(loop.capture, m.target, surface, cal->map);
    std::fprintf(stderr, "%-9s uncompensated: error %.2f %.2f %.2f\n", name.c_str(), raw[0], raw[1], raw[2]);

    for (std::size_t v = 0; v < kVariantCount; ++v) {
      const Variant& variant = kVariants[v];
      auto made = compensation::Compensator::create(cal->map, cal->mixing, options_of(variant));
      if (!made) return fail(made.status());
      *comp = std::move(*made);
      loop.projector.setTo(cv::Scalar::all(0));
      Case c{appearance, v, {}};
      for (int t = 0; t < n_iter; ++t) {
        Rgb e;
        if (Status s = loop.iterate(surface, m, t == 0, variant.prior, e); !s) return fail(s);
        c.errors.push_back(e);
        if (v < kCases && (t == 0 || t == n_iter - 1)) {
          char file[256];
          std::snprintf(file, sizeof file, "%s/%s_%s_iter%02d.png", out.c_str(), name.c_str(), variant.key, t + 1);
          if (Status s = save_rgb(file, loop.capture); !s) return fail(s);
          if (t == 0 || v == 1)
            figure.add(std::string(variant.key) + ", iteration " + std::to_string(t + 1), loop.capture);
        }
      }
      std::fprintf(stderr, "%-9s %-16s: iteration 1 %.2f, 2 %.2f, %d %.2f (clipped pixels at the end: %d)\n",
                   name.c_str(), variant.key, mean3(c.errors[0]), mean3(c.errors[1]), n_iter, mean3(c.errors.back()),
                   loop.clipped);
      if (v < kCases || std::string(variant.key) == "proposed_eq5") {  // the plot: both cases and the paper's eq. (5)
        PlotSeries ps{name + " " + variant.key,
                      {},
                      cv::Scalar(),
                      variant.method == Method::previous,
                      v == 1 ? 3 : (v < kCases ? 2 : 1)};
        for (const auto& e : c.errors) ps.values.push_back(mean3(e));
        ps.colour = appearance == markers::Appearance::naive       ? cv::Scalar(40, 40, 220)
                    : appearance == markers::Appearance::smoothing ? cv::Scalar(40, 160, 40)
                                                                   : cv::Scalar(200, 90, 20);
        series.push_back(ps);
      }
      cases.push_back(std::move(c));
    }

    // The move, with the method the appliance runs.
    const Variant& proposed = kVariants[1];
    auto made = compensation::Compensator::create(cal->map, cal->mixing, options_of(proposed));
    if (!made) return fail(made.status());
    *comp = std::move(*made);
    Move mv{appearance, {}};
    if (Status s = run_move(rig, cone, layout, appearance, *distance, n_iter, surface, m, proposed, *prior_contrast,
                            loop, atlas, mv);
        !s)
      return fail(s);
    std::fprintf(stderr, "%-9s proposed after a move, iterations 1..5: camera space+reset", name.c_str());
    for (double e : mv.after[0]) std::fprintf(stderr, " %.2f", e);
    std::fprintf(stderr, " | model space (atlas)");
    for (double e : mv.after[1]) std::fprintf(stderr, " %.2f", e);
    std::fprintf(stderr, " | camera space, no reset");
    for (double e : mv.after[2]) std::fprintf(stderr, " %.2f", e);
    std::fprintf(stderr, "\n");
    move_results.push_back(mv);
  }

  std::vector<Targets> targets;
  for (std::size_t a = 0; a + kVariantCount <= cases.size(); a += kVariantCount) {
    Targets t;
    const double previous_first = mean3(cases[a].errors.front());
    for (std::size_t v = 0; v < kVariantCount; ++v) {
      const auto& e = cases[a + v].errors;
      t.first_over_previous[v] = mean3(e.front()) / previous_first;
      t.second_over_last[v] = mean3(e[1]) / mean3(e.back()) - 1.0;
    }
    targets.push_back(t);
  }

  const cv::Mat plot =
      plot_error_series(series, "Compensation error on the cone (rainbow target)", "mean |C(t) - C|, 0-255 (RGB mean)");
  cv::Mat plot_bgr = plot;  // drawn in BGR already
  if (Status s = image::write_image(out + "/error_per_iteration.png", plot_bgr); !s) return fail(s);
  if (Status s = save_rgb(out + "/fig12.png", figure.compose()); !s) return fail(s);

  if (json) {
    std::printf(
        "{\"distance_mm\": %.1f, \"calibration_distance_mm\": %.1f, \"iterations\": %d, \"prior_contrast\": %.3f, "
        "\"cases\": [",
        *distance, rig.radiometry.reference_distance_mm, n_iter, *prior_contrast);
    auto print_cases = [&](bool ablations) {
      bool first = true;
      for (const auto& c : cases) {
        if ((c.variant >= kCases) != ablations) continue;
        const Variant& v = kVariants[c.variant];
        std::printf(
            "%s{\"appearance\": \"%s\", \"method\": \"%s\", \"foreshortening\": %s, "
            "\"printed_prior\": %s, \"error_per_iteration\": [",
            first ? "" : ", ", markers::to_string(c.appearance), v.key, v.foreshortening ? "true" : "false",
            v.prior ? "true" : "false");
        first = false;
        for (std::size_t t = 0; t < c.errors.size(); ++t) {
          const auto& e = c.errors[t];
          std::printf("%s[%.3f, %.3f, %.3f]", t ? ", " : "", e[0], e[1], e[2]);
        }
        std::printf("]}");
      }
    };
    print_cases(false);
    std::printf("], \"ablations\": [");
    print_cases(true);
    std::printf("], \"targets\": [");
    for (std::size_t a = 0; a < targets.size(); ++a) {
      const auto& t = targets[a];
      std::printf("%s{\"appearance\": \"%s\", \"iteration1_over_previous\": {", a ? ", " : "",
                  markers::to_string(cases[kVariantCount * a].appearance));
      for (std::size_t v = 1; v < kVariantCount; ++v)
        std::printf("%s\"%s\": %.3f", v > 1 ? ", " : "", kVariants[v].key, t.first_over_previous[v]);
      std::printf("}, \"iteration2_over_last_minus_1\": {");
      for (std::size_t v = 0; v < kVariantCount; ++v)
        std::printf("%s\"%s\": %.3f", v ? ", " : "", kVariants[v].key, t.second_over_last[v]);
      std::printf("}}");
    }
    std::printf("], \"after_move\": [");
    const char* names[] = {"camera_space_reset", "model_space_atlas", "camera_space_no_reset"};
    for (std::size_t a = 0; a < move_results.size(); ++a) {
      const auto& mv = move_results[a];
      std::printf("%s{\"appearance\": \"%s\", \"method\": \"proposed\"", a ? ", " : "",
                  markers::to_string(mv.appearance));
      for (std::size_t w = 0; w < 3; ++w) {
        std::printf(", \"%s\": [", names[w]);
        for (std::size_t t = 0; t < mv.after[w].size(); ++t) std::printf("%s%.3f", t ? ", " : "", mv.after[w][t]);
        std::printf("]");
      }
      std::printf("}");
    }
    std::printf("]}\n");
  } else {
    std::printf(
        "mean |C(t) - C| per channel (R G B, 0-255) over the projected surface; cone at %.0f mm, calibration at %.0f "
        "mm\n",
        *distance, rig.radiometry.reference_distance_mm);
    std::printf(
        "proposed = eq. (5) x foreshortening, A(0) from the printed reflectance; ablations: proposed_eq5 = "
        "eq. (5) alone, proposed_eq5_cos = without the prior, previous_prior = eq. (3) with the prior; prior "
        "contrast x%.2f of the print's\n",
        *prior_contrast);
    std::printf("%-4s", "it");
    for (const auto& c : cases)
      std::printf(" | %-9s %-16s", markers::to_string(c.appearance), kVariants[c.variant].key);
    std::printf("\n");
    for (int t = 0; t < n_iter; ++t) {
      std::printf("%-4d", t + 1);
      for (const auto& c : cases) {
        const auto& e = c.errors[static_cast<std::size_t>(t)];
        std::printf(" | %5.1f %5.1f %5.1f         ", e[0], e[1], e[2]);
      }
      std::printf("\n");
    }
    std::printf(
        "\ntargets: iteration 1 over the previous method's (<= 0.5); iteration 2 over iteration %d (<= +10%%)\n",
        n_iter);
    char last_label[32];
    std::snprintf(last_label, sizeof last_label, "it2/it%d-1", n_iter);
    std::printf("%-10s %-18s %12s %12s\n", "appearance", "method", "it1/previous", last_label);
    for (std::size_t a = 0; a < targets.size(); ++a) {
      const auto& t = targets[a];
      for (std::size_t v = 0; v < kVariantCount; ++v) {
        char ratio[32] = "-";
        if (v > 0) std::snprintf(ratio, sizeof ratio, "%.2f", t.first_over_previous[v]);
        std::printf("%-10s %-18s %12s %+11.1f%%\n", markers::to_string(cases[kVariantCount * a].appearance),
                    kVariants[v].key, ratio, 100 * t.second_over_last[v]);
      }
    }
    std::printf("\nafter a move (6 deg about the axis, 4 mm sideways), proposed, mean error of iterations 1..5:\n");
    for (const auto& mv : move_results) {
      std::printf("%-9s", markers::to_string(mv.appearance));
      const char* labels[] = {"camera+reset", "model space", "camera, stale"};
      for (std::size_t w = 0; w < 3; ++w) {
        std::printf(" | %s", labels[w]);
        for (double e : mv.after[w]) std::printf(" %5.2f", e);
      }
      std::printf("\n");
    }
    std::printf("wrote %s/{fig12,target,error_per_iteration,*_uncompensated,*_iter01,*_iter%02d}.png\n", out.c_str(),
                n_iter);
  }
  return 0;
}

}  // namespace fabmark::cli
