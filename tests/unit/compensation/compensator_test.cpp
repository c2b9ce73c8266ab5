// SPDX-License-Identifier: MIT
// The closed loop on synthetic surfaces: convergence to the target where it is
// reachable, to the clamped optimum where it is not, the distance term's first
// iteration, and the guards (division, saturation, unlit, surface change, atlas).
#include "app/compensation/compensator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "app/compensation/target_appearance.hpp"
#include "app/sim/rgb_capture.hpp"
#include "synthetic_rig.hpp"

namespace fabmark::compensation {
namespace {

ColourMixing calibrate(const rig::VirtualWorld& rig) {
  const auto white = testing::plane(rig, rig.radiometry.reference_distance_mm, [](float, float) { return 1.f; });
  auto capture = sim::RgbCapture::create(rig, 3);
  std::vector<cv::Mat> five;
  for (int k = 0; k < kCalibrationColours; ++k) {
    const auto p = calibration_projection(static_cast<CalibrationColour>(k));
    cv::Mat frame(rig.projector.height, rig.projector.width, CV_8UC3, cv::Scalar(p[0], p[1], p[2]));
    cv::Mat img(rig.rgb.height, rig.rgb.width, CV_8UC3);
    sim::RgbCaptureStats stats;
    EXPECT_TRUE(capture->capture(white, Eigen::Vector3f::Ones(), frame, img, stats).is_ok());
    five.push_back(img);
  }
  return *calibrate_colour_mixing(five, rig.rgb, rig.radiometry.reference_distance_mm, ColourMixingOptions{});
}

// Calibrated once for the whole test binary: the fixture is the slow part.
const ColourMixing& shared_mixing() {
  static const ColourMixing m = calibrate(testing::synthetic_rig());
  return m;
}
const PixelMap& shared_map() {
  static const PixelMap m = testing::geometric_map(testing::synthetic_rig());
  return m;
}

// Dark (0.3) disks of radius 8 mm every 40 mm on a 0.9 background; `edge` is the
// distance to the nearest albedo edge, so tests can stay clear of blurred edges.
float disk_albedo(float x, float y, float* edge) {
  const float fx = std::fmod(x + 2000.f, 40.f) - 20.f, fy = std::fmod(y + 2000.f, 40.f) - 20.f;
  const float r = std::sqrt(fx * fx + fy * fy);
  if (edge != nullptr) *edge = std::fabs(r - 8.f);
  return r < 8.f ? 0.3f : 0.9f;
}

struct Loop {
  rig::VirtualWorld rig = testing::synthetic_rig();
  const ColourMixing& mixing = shared_mixing();
  const PixelMap& map = shared_map();
  render::SurfaceBuffer surface;
  Eigen::Vector3f base{0.95f, 0.92f, 0.88f};
  cv::Mat target, distance, projector, captured;
  cv::Mat prior;  // the printed reflectance, if the test gives one
  sim::RgbCapture camera = *sim::RgbCapture::create(rig, 5);

  explicit Loop(double depth) {
    surface = testing::plane(rig, depth, [](float x, float y) { return disk_albedo(x, y, nullptr); });
    distance.create(rig.rgb.height, rig.rgb.width, CV_32F);
    target.create(rig.rgb.height, rig.rgb.width, CV_8UC3);
    for (int y = 0; y < rig.rgb.height; ++y) {
      for (int x = 0; x < rig.rgb.width; ++x) {
        const auto i = static_cast<std::size_t>(y * rig.rgb.width + x);
        distance.at<float>(y, x) = surface.distance[i];
        // Left: dim, reachable on the disks too. Right: bright, beyond the disks' reach.
        target.at<cv::Vec3b>(y, x) = x < rig.rgb.width / 2 ? cv::Vec3b(38, 31, 26) : cv::Vec3b(128, 115, 102);
      }
    }
    projector = cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3);
    captured.create(rig.rgb.height, rig.rgb.width, CV_8UC3);
  }
  // One iteration: compensate from the last capture, project, capture.
  void iterate(Compensator& c, bool first) {
    CompensationFrame f{first ? cv::Mat() : captured, target, distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, prior};
    StepStats stats;
    ASSERT_TRUE(c.step(f, projector, stats).is_ok());
    sim::RgbCaptureStats cs;
    ASSERT_TRUE(camera.capture(surface, base, projector, captured, cs).is_ok());
  }
  // Mean |capture - target| (0-255, all channels) over pixels lit by the projector,
  // at least 4 mm from an albedo edge, in the given half.
  double error(bool right) const {
    double sum = 0;
    std::size_t n = 0;
    for (int y = 0; y < rig.rgb.height; ++y) {
      for (int x = right ? rig.rgb.width / 2 + 8 : 8; x < (right ? rig.rgb.width - 8 : rig.rgb.width / 2 - 8); ++x) {
        const auto i = static_cast<std::size_t>(y * rig.rgb.width + x);
        if (map.projector_of_camera[i] < 0 || y < 60 || y > rig.rgb.height - 60) continue;
        const auto& p = surface.point_model[i];
        float edge = 0;
        disk_albedo(p.x(), p.y(), &edge);
        if (edge < 4.f) continue;
        for (int k = 0; k < 3; ++k) sum += std::abs(captured.at<cv::Vec3b>(y, x)[k] - target.at<cv::Vec3b>(y, x)[k]);
        n += 3;
      }
    }
    return sum / static_cast<double>(n);
  }
};

TEST(Compensator, ConvergesToReachableTargetsAndTheClampedOptimumElsewhere) {
  Loop loop(700);  // the object nearer than the calibration plane (1000 mm)
  auto c = Compensator::create(loop.map, loop.mixing, CompensatorOptions{});
  ASSERT_TRUE(c.is_ok()) << c.status().c_str();
  for (int t = 0; t < 8; ++t) loop.iterate(*c, t == 0);
  const double reachable = loop.error(false);
  std::printf("reachable half: mean |C(t) - C| = %.2f levels after 8 iterations\n", reachable);
  EXPECT_LT(reachable, 1.5);  // noise is about 1 level

  // On the dark disks of the bright half every channel needs more than the projector
  // has: the optimum is full white, giving A ((d / d(t))^2 cos V 1 + E).
  const Eigen::Matrix3f V = loop.rig.radiometry.V.cast<float>();
  const Eigen::Vector3f E = loop.rig.radiometry.E.cast<float>();
  double sum = 0;
  int n = 0, full_white = 0;
  for (int y = 100; y < 860; ++y) {
    for (int x = 700; x < 1200; ++x) {
      const auto i = static_cast<std::size_t>(y * loop.rig.rgb.width + x);
      const auto& p = loop.surface.point_model[i];
      float edge = 0;
      if (disk_albedo(p.x(), p.y(), &edge) > 0.5f || edge < 3.f) continue;
      const float dt = loop.surface.distance[i];
      const float s = (1000.f / dt) * (1000.f / dt) * loop.surface.cos_incidence[i];
      const Eigen::Vector3f best = (0.3f * loop.base).cwiseProduct(s * V * Eigen::Vector3f::Ones() + E) * 255.f;
      for (int k = 0; k < 3; ++k) sum += std::abs(loop.captured.at<cv::Vec3b>(y, x)[k] - best[k]);
      n += 3;
      const auto proj = static_cast<std::size_t>(loop.map.projector_of_camera[i]);
      const auto* o = loop.projector.ptr<std::uint8_t>() + 3 * proj;
      full_white += (o[0] == 255 && o[1] == 255 && o[2] == 255) ? 1 : 0;
    }
  }
  std::printf("unreachable disks: mean |C(t) - clamped optimum| = %.2f levels; %d of %d pixels full white\n", sum / n,
              full_white, n / 3);
  EXPECT_LT(sum / n, 1.5);
  EXPECT_EQ(full_white, n / 3);
}

TEST(Compensator, DistanceTermHalvesTheFirstIterationError) {
  double first[2] = {0, 0};
  for (int m = 0; m < 2; ++m) {
    Loop loop(700);
    CompensatorOptions o;
    o.method = m == 0 ? Method::previous : Method::proposed;
    auto c = Compensator::create(loop.map, loop.mixing, o);
    loop.iterate(*c, true);
    first[m] = loop.error(false);
  }
  std::printf("iteration 1, reachable half: previous %.2f, proposed %.2f levels\n", first[0], first[1]);
  EXPECT_LT(first[1], 0.5 * first[0]);
}

// A(0) from the printed reflectance: where the print is dark the loop starts dark,
// so the first iteration is right on the disks too (with and without the atlas).
TEST(Compensator, PrintedReflectancePriorSetsTheFirstA) {
  double first[2] = {0, 0};
  for (int with_prior = 0; with_prior < 2; ++with_prior) {
    for (int with_atlas = 0; with_atlas < 2; ++with_atlas) {
      Loop loop(700);
      if (with_prior != 0) {
        loop.prior.create(loop.rig.rgb.height, loop.rig.rgb.width, CV_32F);
        std::copy(loop.surface.albedo_visible.begin(), loop.surface.albedo_visible.end(), loop.prior.ptr<float>());
      }
      auto c = *Compensator::create(loop.map, loop.mixing, CompensatorOptions{});
      ReflectanceAtlas atlas(16);
      if (with_atlas != 0) c.set_atlas(&atlas);
      loop.iterate(c, true);
      if (with_atlas == 0) first[with_prior] = loop.error(false);
      // The disk centred at (20, 20) mm on the plane, under the projector.
      std::size_t best = 0;
      float nearest = 1e9f;
      for (std::size_t i = 0; i < loop.surface.point_model.size(); ++i) {
        const float r = (loop.surface.point_model[i].head<2>() - Eigen::Vector2f(20, 20)).norm();
        if (loop.map.projector_of_camera[i] >= 0 && r < nearest) nearest = r, best = i;
      }
      ASSERT_LT(nearest, 1.f);
      const Eigen::Vector3f a = c.reflectance(loop.map.projector_of_camera[best]);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a[k], with_prior != 0 ? 0.3f : 1.f, 1e-3f) << "prior " << with_prior << " atlas " << with_atlas;
    }
  }
  std::printf("iteration 1, reachable half: A(0) = 1 %.2f, A(0) = printed %.2f levels\n", first[0], first[1]);
  EXPECT_LT(first[1], 0.5 * first[0]);
}

// A 2x1 camera and projector with the identity map, V = I, E = 0.05, d = 1000 mm.
struct Tiny {
  PixelMap map;
  ColourMixing mixing;
  Tiny() {
    map.camera_width = map.projector_width = 2;
    map.camera_height = map.projector_height = 1;
    map.projector_of_camera = {0, 1};
    map.camera_of_projector = {0, 1};
    mixing.width = 2;
    mixing.height = 1;
    mixing.plane_distance_mm = 1000;
    mixing.V.assign(2, Eigen::Matrix3f::Identity() * 0.5f);
    mixing.E.assign(2, Eigen::Vector3f::Constant(0.05f));
    mixing.distance_mm.assign(2, 1000.f);
    mixing.valid.assign(2, 1);
  }
};

cv::Mat rgb(std::uint8_t a, std::uint8_t b) {
  cv::Mat m(1, 2, CV_8UC3);
  m.at<cv::Vec3b>(0, 0) = cv::Vec3b(a, a, a);
  m.at<cv::Vec3b>(0, 1) = cv::Vec3b(b, b, b);
  return m;
}

TEST(Compensator, Equation5AndGuards) {
  Tiny tiny;
  auto c = *Compensator::create(tiny.map, tiny.mixing, CompensatorOptions{});
  cv::Mat out = cv::Mat::zeros(1, 2, CV_8UC3);
  cv::Mat distance(1, 2, CV_32F, cv::Scalar(500.f));
  StepStats stats;
  // Eq. (5) with A = 1: P = (500 / 1000)^2 (C - E) / 0.5 = 0.5 (C - E).
  ASSERT_TRUE(c.step({cv::Mat(), rgb(102, 0), distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0)[0], std::lround(0.5 * (102 - 0.05 * 255)));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1)[0], 0);  // C = 0 < E: clamped at black, no division by zero
  EXPECT_EQ(stats.clamped, 1);

  // Capture half the light: A(1) = 0.5; a clipped capture only raises A.
  ASSERT_TRUE(
      c.step({rgb(51, 255), rgb(102, 0), distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  EXPECT_NEAR(c.reflectance(0)[0], 0.5f, 0.01f);
  EXPECT_GE(c.reflectance(1)[0], 1.f);
  EXPECT_EQ(stats.saturated, 1);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(c.reflectance(1)[k]));

  // A black capture drives A down, but never below the bound nor by more than 4x.
  ASSERT_TRUE(c.step({rgb(0, 0), rgb(102, 0), distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  EXPECT_NEAR(c.reflectance(0)[0], 0.125f, 1e-3f);

  // No surface under pixel 1: black, and what its camera pixel sees next (not lit
  // by this projection) does not touch A.
  cv::Mat gone = distance.clone();
  gone.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(c.step({rgb(0, 0), rgb(102, 102), gone, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(stats.lit, 1);
  const float a1 = c.reflectance(1)[0];
  ASSERT_TRUE(c.step({rgb(0, 200), rgb(102, 102), gone, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  EXPECT_EQ(c.reflectance(1)[0], a1);
}

TEST(Compensator, ForeshorteningTermDividesByTheModelsCosine) {
  Tiny tiny;
  CompensatorOptions o;
  o.foreshortening = true;
  auto c = *Compensator::create(tiny.map, tiny.mixing, o);
  cv::Mat out = cv::Mat::zeros(1, 2, CV_8UC3);
  cv::Mat distance(1, 2, CV_32F, cv::Scalar(1000.f));
  cv::Mat cosine(1, 2, CV_32F);
  cosine.at<float>(0, 0) = 0.5f;
  cosine.at<float>(0, 1) = 0.01f;  // grazing: bounded by min_cos
  StepStats stats;
  EXPECT_FALSE(
      c.step({cv::Mat(), rgb(64, 64), distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  ASSERT_TRUE(c.step({cv::Mat(), rgb(64, 20), distance, cv::Mat(), cv::Rect(), cosine, {}, {}}, out, stats).is_ok());
  // P = (C - E) / 0.5 / cos: (64 - 12.75) / 0.5 / 0.5 and (20 - 12.75) / 0.5 / 0.15.
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0)[0], std::lround((64 - 0.05 * 255) / 0.25));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1)[0], std::lround((20 - 0.05 * 255) / 0.5 / 0.15));
}

// Several objects share one surface memory: the same model point on two objects
// gets two keys (the object in the top two bits), neither of them "no surface",
// and each object keeps its own voxels apart from its neighbours' as one object does.
TEST(SurfaceKey, TheObjectTakesTheTopBitsAndNoKeyIsZero) {
  const Eigen::Vector3f origin = Eigen::Vector3f::Constant(-256.f);
  std::vector<std::uint32_t> seen;
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(10.2f, -3.7f, 55.f),
                                   Eigen::Vector3f(1e4f, 1e4f, 1e4f), Eigen::Vector3f(-1e4f, -1e4f, -1e4f)}) {
    const std::uint32_t base = surface_key(p, origin, 0.5f);
    for (std::uint32_t k = 0; k < 4; ++k) {
      const std::uint32_t key = surface_key(p, origin, 0.5f, k);
      EXPECT_NE(key, 0u);
      EXPECT_EQ(key >> 30, k);
      EXPECT_EQ(key & ((1u << 30) - 1), base);  // the voxel is the same; only the object differs
      EXPECT_EQ(std::count(seen.begin(), seen.end(), key), 0) << "a key shared by two objects or voxels";
      seen.push_back(key);
    }
  }
}

TEST(Compensator, SurfaceChangeResetsAOrFetchesItFromTheAtlas) {
  Tiny tiny;
  cv::Mat out = cv::Mat::zeros(1, 2, CV_8UC3);
  cv::Mat distance(1, 2, CV_32F, cv::Scalar(1000.f));
  cv::Mat keys(1, 2, CV_32S);
  keys.at<std::int32_t>(0, 0) = 10;
  keys.at<std::int32_t>(0, 1) = 20;
  cv::Mat swapped(1, 2, CV_32S);
  swapped.at<std::int32_t>(0, 0) = 20;
  swapped.at<std::int32_t>(0, 1) = 10;
  for (int with_atlas = 0; with_atlas < 2; ++with_atlas) {
    auto c = *Compensator::create(tiny.map, tiny.mixing, CompensatorOptions{});
    ReflectanceAtlas atlas(8);
    if (with_atlas != 0) c.set_atlas(&atlas);
    StepStats stats;
    const cv::Mat target = rgb(100, 100);
    ASSERT_TRUE(c.step({cv::Mat(), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    // Surface 10 reflects 0.4, surface 20 reflects 0.8 of what was predicted.
    ASSERT_TRUE(c.step({rgb(40, 80), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    EXPECT_NEAR(c.reflectance(0)[1], 0.4f, 0.01f);
    // The object moves: the pixels swap surfaces (no new capture this step).
    ASSERT_TRUE(c.step({cv::Mat(), target, distance, swapped, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    EXPECT_EQ(stats.reset, 2);
    if (with_atlas == 0) {
      EXPECT_EQ(c.reflectance(0)[1], 1.f);  // unknown again: A(0)
      EXPECT_EQ(c.reflectance(1)[1], 1.f);
    } else {
      EXPECT_NEAR(c.reflectance(0)[1], 0.8f, 0.01f);  // surface 20's A followed it
      EXPECT_NEAR(c.reflectance(1)[1], 0.4f, 0.01f);
    }
  }
}

// The surface memory: A is learnt from a capture against the frame that was shown
// during its exposure (mixed by shares when it straddled a flip), stored under the
// surface's key, and every later step takes it from there wherever that surface is.
TEST(Compensator, SurfaceMemoryLearnsFromTheFramesShownAndFollowsTheSurface) {
  Tiny tiny;  // V = 0.5 I, E = 0.05, d = d(t): the light of P is L = 0.5 P + 0.05
  cv::Mat distance(1, 2, CV_32F, cv::Scalar(1000.f));
  cv::Mat keys(1, 2, CV_32S), swapped(1, 2, CV_32S);
  keys.at<std::int32_t>(0, 0) = swapped.at<std::int32_t>(0, 1) = 10;
  keys.at<std::int32_t>(0, 1) = swapped.at<std::int32_t>(0, 0) = 20;
  for (int straddle = 0; straddle < 2; ++straddle) {
    auto c = *Compensator::create(tiny.map, tiny.mixing, CompensatorOptions{});
    ReflectanceAtlas memory(8);
    c.set_surface_memory(&memory);
    cv::Mat out = cv::Mat::zeros(1, 2, CV_8UC3);
    StepStats stats;
    const cv::Mat target = rgb(60, 60);
    ASSERT_TRUE(c.step({cv::Mat(), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    // A capture goes to learn(), never to step(), with a surface memory.
    EXPECT_FALSE(c.step({rgb(1, 1), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    // Surface 10 reflects 0.4 and surface 20 0.8 of the light they got; with a
    // straddling exposure, half of it was under a black frame (light E alone).
    const cv::Mat black = cv::Mat::zeros(1, 2, CV_8UC3);
    const float share = straddle != 0 ? 0.5f : 1.f;
    cv::Mat capture(1, 2, CV_8UC3);
    for (int x = 0; x < 2; ++x) {
      const float reflectance = x == 0 ? 0.4f : 0.8f;
      for (int k = 0; k < 3; ++k) {
        const float light = share * (0.5f * out.at<cv::Vec3b>(0, x)[k] / 255.f + 0.05f) + (1 - share) * 0.05f;
        capture.at<cv::Vec3b>(0, x)[k] = static_cast<std::uint8_t>(std::lround(255.f * reflectance * light));
      }
    }
    // Bound: the capture is rounded to a level, so A = C / L is off by at most half
    // a level relative to the capture's level.
    const auto bound = [&](int x, float reflectance) {
      return reflectance * 0.5f / static_cast<float>(capture.at<cv::Vec3b>(0, x)[1]);
    };
    Observation o;
    o.capture = capture;
    o.distance_mm = distance;
    o.surface_key = keys;
    o.shown[0] = straddle != 0 ? black : out.clone();
    if (straddle != 0) o.shown[1] = out.clone();
    o.first_share = 1 - share;
    LearnStats learnt;
    ASSERT_TRUE(c.learn(o, learnt).is_ok());
    EXPECT_EQ(learnt.observed, 2);
    // The object moves: the pixels swap surfaces, and each takes its surface's A.
    ASSERT_TRUE(c.step({cv::Mat(), target, distance, swapped, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    EXPECT_NEAR(c.reflectance(0)[1], 0.8f, bound(1, 0.8f)) << "straddle " << straddle;
    EXPECT_NEAR(c.reflectance(1)[1], 0.4f, bound(0, 0.4f)) << "straddle " << straddle;
  }
}

// A hand over pixel 1 (options.occlusion_spread): both pixels have learnt a white
// surface (0.8 in every channel); then pixel 1's camera sees skin, 0.55 / 0.40 /
// 0.30 of the light in R, G, B (ratios to the held A spreading 1.8x, beyond 1.35),
// while pixel 0 sees the object dimmed to 0.6 in every channel (a shadow or a
// change of light: ratios alike, no spread). Pixel 1 is not learnt from and its
// projector pixel stays black for the hold; pixel 0 is learnt and lit; after the
// hold, with the hand gone, pixel 1 is lit again.
TEST(Compensator, AColourTheModelDoesNotPredictIsMaskedAndNotLearntFrom) {
  Tiny tiny;  // L = 0.5 P + 0.05 at d = d(t)
  CompensatorOptions options;
  options.occlusion_spread = 1.35f;
  options.occlusion_hold_steps = 3;
  auto c = *Compensator::create(tiny.map, tiny.mixing, options);
  ReflectanceAtlas memory(8);
  c.set_surface_memory(&memory);
  cv::Mat distance(1, 2, CV_32F, cv::Scalar(1000.f));
  cv::Mat keys(1, 2, CV_32S);
  keys.at<std::int32_t>(0, 0) = 10;
  keys.at<std::int32_t>(0, 1) = 20;
  const cv::Mat target = rgb(60, 60);
  cv::Mat out = cv::Mat::zeros(1, 2, CV_8UC3);
  StepStats stats;
  // The capture of what `out` lit, with each pixel's reflectance per channel.
  const auto seen = [&](const Eigen::Vector3f& r0, const Eigen::Vector3f& r1) {
    cv::Mat capture(1, 2, CV_8UC3);
    for (int x = 0; x < 2; ++x)
      for (int k = 0; k < 3; ++k) {
        const float light = 0.5f * out.at<cv::Vec3b>(0, x)[k] / 255.f + 0.05f;
        capture.at<cv::Vec3b>(0, x)[k] = static_cast<std::uint8_t>(std::lround(255.f * (x == 0 ? r0 : r1)[k] * light));
      }
    Observation o;
    o.capture = capture;
    o.distance_mm = distance;
    o.surface_key = keys;
    o.shown[0] = out.clone();
    return o;
  };
  const Eigen::Vector3f white = Eigen::Vector3f::Constant(0.8f), skin(0.55f, 0.40f, 0.30f);
  LearnStats learnt;
  for (int i = 0; i < 3; ++i) {  // the white surface learnt
    ASSERT_TRUE(c.step({cv::Mat(), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    ASSERT_TRUE(c.learn(seen(white, white), learnt).is_ok());
    EXPECT_EQ(learnt.occluded, 0);
  }
  ASSERT_TRUE(c.step({cv::Mat(), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  const cv::Vec3b lit = out.at<cv::Vec3b>(0, 1);
  ASSERT_GT(lit[0], 0);
  const float a1 = c.reflectance(1)[0];
  ASSERT_TRUE(c.learn(seen(Eigen::Vector3f::Constant(0.6f), skin), learnt).is_ok());
  EXPECT_EQ(learnt.occluded, 1);
  EXPECT_EQ(learnt.observed, 1);
  for (int i = 0; i < 2; ++i) {  // within the hold
    ASSERT_TRUE(c.step({cv::Mat(), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
    EXPECT_EQ(out.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0)) << "step " << i;
    EXPECT_GT(out.at<cv::Vec3b>(0, 0)[0], lit[0]);  // pixel 0 learnt its darker A: more light
    EXPECT_EQ(stats.masked, 1);
    EXPECT_EQ(c.reflectance(1)[0], a1);  // skin was not learnt as the surface
  }
  ASSERT_TRUE(c.step({cv::Mat(), target, distance, keys, cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1), lit);  // the hold is over: lit as before
  EXPECT_EQ(stats.masked, 0);
}

// A plane of dark disks learnt at one position, then moved 6 mm sideways: with the
// surface memory the first frame at the new position is as good as a converged
// one; reset per camera pixel, the disks are learnt again from A(0).
TEST(Compensator, SurfaceMemoryKeepsAOnAMovingSurface) {
  // Keys have 1024 cells per axis: 1 mm voxels cover the 640 mm the plane spans in
  // view at 700 mm (the appliance's 0.5 mm cover 512 mm, for objects far smaller).
  const SurfaceKeying keying{Eigen::Vector3f(-400.f, -400.f, 0.f), 1.f};
  const auto keys_of = [&](const render::SurfaceBuffer& surface, int w, int h) {
    cv::Mat keys(h, w, CV_32S);
    for (std::size_t i = 0; i < surface.point_model.size(); ++i)
      keys.ptr<std::int32_t>()[i] =
          std::isfinite(surface.distance[i])
              ? static_cast<std::int32_t>(surface_key(surface.point_model[i], keying.origin, keying.voxel_mm))
              : 0;
    return keys;
  };
  double moved_error[2] = {0, 0};
  for (int memory_on = 0; memory_on < 2; ++memory_on) {
    Loop loop(700);
    const int w = loop.rig.rgb.width, h = loop.rig.rgb.height;
    auto c = *Compensator::create(loop.map, loop.mixing, CompensatorOptions{});
    ReflectanceAtlas memory(22);
    if (memory_on != 0) c.set_surface_memory(&memory);
    cv::Mat keys = keys_of(loop.surface, w, h);
    const auto iterate = [&](bool first) {
      StepStats stats;
      const cv::Mat capture = memory_on != 0 || first ? cv::Mat() : loop.captured;
      ASSERT_TRUE(
          c.step({capture, loop.target, loop.distance, keys, cv::Rect(), cv::Mat(), {}, {}}, loop.projector, stats)
              .is_ok());
      sim::RgbCaptureStats cs;
      ASSERT_TRUE(loop.camera.capture(loop.surface, loop.base, loop.projector, loop.captured, cs).is_ok());
      if (memory_on != 0) {
        Observation o;
        o.capture = loop.captured;
        o.distance_mm = loop.distance;
        o.surface_key = keys;
        o.shown[0] = loop.projector;
        LearnStats learnt;
        ASSERT_TRUE(c.learn(o, learnt).is_ok());
      }
    };
    for (int t = 0; t < 8; ++t) iterate(t == 0);
    const double converged = loop.error(false);
    // Move: the plane's points (model frame) are now 6 mm further along x under
    // each pixel; the albedo pattern moves with them.
    loop.surface = testing::plane(loop.rig, 700, [](float x, float y) { return disk_albedo(x + 6.f, y, nullptr); });
    for (auto& p : loop.surface.point_model) p.x() += 6.f;
    keys = keys_of(loop.surface, w, h);
    iterate(false);
    moved_error[memory_on] = loop.error(false);
    std::printf("%s: converged %.2f, first frame after a 6 mm move %.2f levels\n",
                memory_on != 0 ? "surface memory" : "per camera pixel", converged, moved_error[memory_on]);
    if (memory_on != 0) {
      EXPECT_LT(moved_error[1], 1.5);  // the converged loop's bound: noise is about 1 level
    }
  }
  EXPECT_LT(2 * moved_error[1], moved_error[0]);
}

// The whole step, every kernel path this CPU has against the single-lane one: the
// same projector frames, A and statistics over a closed loop, with an ROI whose
// edges fall inside the pixel blocks and a surface change half way.
TEST(Compensator, EveryKernelPathGivesTheSameLoop) {
  Loop a(700), b(700);
  for (const kernel::Path path : {kernel::Path::portable, kernel::Path::avx2}) {
    if (!kernel::available(path)) continue;
    for (int with_atlas = 0; with_atlas < 2; ++with_atlas) {
      a.projector.setTo(cv::Scalar::all(0));
      b.projector.setTo(cv::Scalar::all(0));
      auto ca = *Compensator::create(a.map, a.mixing, CompensatorOptions{});
      auto cb = *Compensator::create(b.map, b.mixing, CompensatorOptions{});
      ReflectanceAtlas atlas_a(16), atlas_b(16);
      if (with_atlas != 0) {
        ca.set_atlas(&atlas_a);
        cb.set_atlas(&atlas_b);
      }
      ASSERT_TRUE(ca.set_kernel_path(kernel::Path::single_lane));
      ASSERT_TRUE(cb.set_kernel_path(path));
      cv::Mat keys(a.target.size(), CV_32S);
      for (int i = 0; i < keys.rows * keys.cols; ++i) keys.ptr<std::int32_t>()[i] = 1 + i / 7;
      for (int t = 0; t < 4; ++t) {
        if (t == 2) keys += cv::Scalar(3);  // the surface moves under every pixel
        const cv::Rect roi(13, 7, 301, 203);
        StepStats sa, sb;
        ASSERT_TRUE(ca.step({t == 0 ? cv::Mat() : a.captured, a.target, a.distance, keys, roi, cv::Mat(), {}, {}},
                            a.projector, sa)
                        .is_ok());
        ASSERT_TRUE(cb.step({t == 0 ? cv::Mat() : b.captured, b.target, b.distance, keys, roi, cv::Mat(), {}, {}},
                            b.projector, sb)
                        .is_ok());
        EXPECT_EQ(cv::norm(a.projector, b.projector, cv::NORM_INF), 0) << "path " << static_cast<int>(path);
        EXPECT_EQ(sa.lit, sb.lit);
        EXPECT_EQ(sa.clamped, sb.clamped);
        EXPECT_EQ(sa.saturated, sb.saturated);
        EXPECT_EQ(sa.reset, sb.reset);
        EXPECT_GT(sa.lit, 10000);
        sim::RgbCaptureStats cs;
        ASSERT_TRUE(a.camera.capture(a.surface, a.base, a.projector, a.captured, cs).is_ok());
        b.captured = a.captured.clone();  // one capture for both, so only the kernels differ
      }
      for (int j = 0; j < a.projector.rows * a.projector.cols; j += 97) {
        EXPECT_EQ(ca.reflectance(j), cb.reflectance(j));
      }
    }
  }
}

// A disk of surface (distance finite within `radius` px of the camera point
// (cx, cy), infinite elsewhere) on the synthetic rig: the silhouette the step's row
// spans have to follow.
cv::Mat disk_distance(const rig::VirtualWorld& rig, float cx, float cy, float radius) {
  cv::Mat d(rig.rgb.height, rig.rgb.width, CV_32F);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      d.at<float>(y, x) = std::hypot(x - cx, y - cy) < radius ? 700.f : std::numeric_limits<float>::infinity();
  return d;
}

// The row spans surface_roi() gives change nothing but the work: over a disk that
// moves each step, the step given the spans writes the same projector frames,
// byte for byte, as the step that scans for them, and black wherever the disk left.
TEST(Compensator, RowSpansFromSurfaceRoiGiveTheSameFramesAsScanning) {
  const rig::VirtualWorld rig = testing::synthetic_rig();
  const PixelMap& map = shared_map();
  auto with_rows = *Compensator::create(map, shared_mixing(), CompensatorOptions{});
  auto scanning = *Compensator::create(map, shared_mixing(), CompensatorOptions{});
  cv::Mat out_rows = cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3);
  cv::Mat out_scan = out_rows.clone();
  const cv::Mat target(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(90, 70, 50));
  const cv::Mat capture(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(80, 75, 60));
  std::vector<ColumnSpan> rows(static_cast<std::size_t>(rig.projector.height));
  int lit_total = 0;
  for (int t = 0; t < 6; ++t) {
    // Moves 70 px right each step, and shrinks: pixels at the old left edge are left.
    const cv::Mat distance = disk_distance(rig, 300.f + 70.f * t, 400.f + 15.f * t, 180.f - 10.f * t);
    const cv::Rect roi = surface_roi(distance, map.projector_of_camera, map.projector_width, rows);
    ASSERT_FALSE(roi.empty());
    const cv::Mat cap = t == 0 ? cv::Mat() : capture;
    StepStats a, b;
    ASSERT_TRUE(with_rows.step({cap, target, distance, cv::Mat(), roi, cv::Mat(), rows, {}}, out_rows, a).is_ok());
    ASSERT_TRUE(scanning.step({cap, target, distance, cv::Mat(), roi, cv::Mat(), {}, {}}, out_scan, b).is_ok());
    EXPECT_EQ(a.lit, b.lit) << "step " << t;
    EXPECT_EQ(a.clamped, b.clamped) << "step " << t;
    EXPECT_EQ(cv::norm(out_rows, out_scan, cv::NORM_INF), 0.0) << "step " << t;
    lit_total += a.lit;
    // Every projector pixel whose camera pixel sees no surface is black.
    int stray = 0;
    for (std::size_t j = 0; j < map.camera_of_projector.size(); ++j) {
      const std::int32_t c = map.camera_of_projector[j];
      const bool surface = c >= 0 && std::isfinite(distance.ptr<float>()[c]);
      const auto* o = out_rows.ptr<std::uint8_t>() + 3 * j;
      stray += !surface && (o[0] | o[1] | o[2]) != 0 ? 1 : 0;
    }
    EXPECT_EQ(stray, 0) << "step " << t;
  }
  EXPECT_GT(lit_total, 6 * 50000);  // the disks were really lit (each about 60 000 pixels and more)
  // A span list of the wrong length is refused, naming both sizes.
  StepStats stats;
  const std::vector<ColumnSpan> short_rows(3);
  const Status s = with_rows.step(
      {cv::Mat(), target, disk_distance(rig, 300, 400, 100), cv::Mat(), cv::Rect(), cv::Mat(), short_rows, {}},
      out_rows, stats);
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(std::string(s.c_str()).find("3 row spans"), std::string::npos) << s.c_str();
}

// Pixels the step stops visiting (outside the roi) are marked unlit: when the roi
// comes back, the capture of the black they got in between does not teach A.
TEST(Compensator, PixelsOutsideTheRoiAreNotLearntFromAfterwards) {
  const rig::VirtualWorld rig = testing::synthetic_rig();
  const PixelMap& map = shared_map();
  auto c = *Compensator::create(map, shared_mixing(), CompensatorOptions{});
  cv::Mat out = cv::Mat::zeros(rig.projector.height, rig.projector.width, CV_8UC3);
  const cv::Mat target(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(90, 70, 50));
  const cv::Mat lit_capture(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(80, 62, 44));
  const cv::Mat dark_capture(rig.rgb.height, rig.rgb.width, CV_8UC3, cv::Scalar(2, 2, 2));
  const cv::Mat distance = disk_distance(rig, 400, 400, 150);
  const int centre = map.projector_of_camera[static_cast<std::size_t>(400 * rig.rgb.width + 400)];
  ASSERT_GE(centre, 0);
  StepStats stats;
  ASSERT_TRUE(c.step({cv::Mat(), target, distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  ASSERT_TRUE(c.step({lit_capture, target, distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  const Eigen::Vector3f learnt = c.reflectance(centre);
  EXPECT_LT(learnt[0], 0.99f);  // the capture was darker than predicted: A fell
  const auto* o = out.ptr<std::uint8_t>() + 3 * centre;
  ASSERT_NE(o[0] | o[1] | o[2], 0);
  // A step whose roi misses the disk: black there.
  ASSERT_TRUE(
      c.step({lit_capture, target, distance, cv::Mat(), cv::Rect(1000, 700, 20, 20), cv::Mat(), {}, {}}, out, stats)
          .is_ok());
  EXPECT_EQ(o[0] | o[1] | o[2], 0);
  // Back: the capture shows the black of the last projection; A keeps what it knew.
  ASSERT_TRUE(c.step({dark_capture, target, distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats).is_ok());
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(c.reflectance(centre)[k], learnt[k]) << "channel " << k;
  EXPECT_NE(o[0] | o[1] | o[2], 0);
}

TEST(Compensator, RejectsInputsOfTheWrongShape) {
  Tiny tiny;
  auto c = *Compensator::create(tiny.map, tiny.mixing, CompensatorOptions{});
  cv::Mat out = cv::Mat::zeros(1, 2, CV_8UC3);
  StepStats stats;
  cv::Mat distance(1, 2, CV_32F, cv::Scalar(1000.f));
  EXPECT_FALSE(
      c.step({cv::Mat(), cv::Mat(1, 3, CV_8UC3), distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, out, stats)
          .is_ok());
  cv::Mat small = cv::Mat::zeros(1, 1, CV_8UC3);
  EXPECT_FALSE(
      c.step({cv::Mat(), rgb(1, 1), distance, cv::Mat(), cv::Rect(), cv::Mat(), {}, {}}, small, stats).is_ok());
  tiny.mixing.width = 3;
  EXPECT_FALSE(Compensator::create(tiny.map, tiny.mixing, CompensatorOptions{}).is_ok());
}

}  // namespace
}  // namespace fabmark::compensation
