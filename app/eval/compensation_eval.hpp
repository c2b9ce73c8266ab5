// SPDX-License-Identifier: MIT
// `fabmark eval compensation` as a protocol: the paper's section 4.3 experiment
// run through the compensation stage that ships (pipeline::CompensationStage,
// built by pipeline/compensation_inputs.hpp from the rig file that calibration on
// the rig wrote), closed through the virtual rig's projector and RGB camera.
//
// The cone (the 17-marker test layout) stands still at `distance_mm` from the RGB
// camera; the appliance's tracker estimates its pose from one rendered IR pair,
// and every variant projects with that estimate. Nothing on the estimation side
// comes from the simulator: the target, d(t), cos(theta) and A(0) are the stage's
// own renders of its model at the estimated pose in the calibrated camera. The
// truth only scores: each capture is compared with the target rendered at the true
// pose in the true camera, over the object's pixels that the projector reaches.
//
// Variants (the first kCompensationCases are the cases the paper compares):
//   previous          Fujii et al., eqs. (3), (4), A(0) = 1;
//   proposed          what the appliance runs: eq. (5), the model's foreshortening,
//                     A(0) from the printed layout at its nominal print colour;
//   proposed_eq5      eq. (5) alone (the paper's formula exactly);
//   proposed_eq5_cos  eq. (5) with the foreshortening, A(0) = 1;
//   previous_prior    eqs. (3), (4) with the printed A(0).
// After the cases, the move: converge, turn the cone 6 degrees about its axis and
// shift it 4 mm over twelve IR frames that the tracker follows, and score five
// iterations with its last pose for each way the stage can keep A (per camera
// pixel reset where the surface changed; in model space; per camera pixel never
// reset).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "app/compensation/compensator.hpp"
#include "app/eval/image_metrics.hpp"
#include "app/markers/marker_geometry.hpp"
#include "app/rig/rig_file.hpp"
#include "platform/status.hpp"

namespace fabmark::eval {

struct CompensationVariant {
  const char* key;  // JSON "method", the label in tables and file names
  compensation::Method method;
  bool foreshortening;  // the model's cos(theta) divided out too
  bool prior;           // A(0) from the printed layout
};
inline constexpr CompensationVariant kCompensationVariants[] = {
    {"previous", compensation::Method::previous, false, false},
    {"proposed", compensation::Method::proposed, true, true},
    {"proposed_eq5", compensation::Method::proposed, false, false},
    {"proposed_eq5_cos", compensation::Method::proposed, true, false},
    {"previous_prior", compensation::Method::previous, false, true},
};
inline constexpr std::size_t kCompensationCases = 2;
inline constexpr std::size_t kCompensationVariantCount = std::size(kCompensationVariants);

struct CompensationEvalOptions {
  // The cone's middle from the RGB camera: nearer than the calibration (1000 mm on
  // the paper rig), where eq. (5)'s distance term matters, and far enough for both
  // IR cameras to see six of its test markers (at 800 mm the covering markers drop
  // to four and the tracker cannot place the cone).
  double distance_mm = 850;
  int iterations = 15;
  std::uint64_t seed = 1;
  double move_start_rad = 0;                    // the cone's turn about its axis before the move
  std::function<void(const std::string&)> log;  // a line of progress per case
};

using Rgb = std::array<double, 3>;

// One iteration's capture against the true target.
struct IterationScore {
  Rgb error{};                         // mean |capture - target| per channel, 0-255
  ImageMetrics object, markers, rest;  // over the object; its printed markers; the rest of it
};

struct CompensationCase {
  markers::Appearance appearance = markers::Appearance::naive;
  std::size_t variant = 0;  // index into kCompensationVariants
  std::vector<IterationScore> iterations;
  int clipped_pixels = 0;  // camera pixels above full scale in the last capture
};

// The pose the stage was given, scored against the truth.
struct TrackedPose {
  markers::Appearance appearance = markers::Appearance::naive;
  bool moved = false;
  double marker_error_mm = 0;  // mean distance of the layout's markers, estimated vs true pose
  int markers = 0;             // markers the tracker used
};

// The ways the stage can keep A (CompensationStageConfig::ReflectanceMemory), in
// the order of CompensationMove::after; the first is the appliance's.
inline constexpr std::size_t kMemoryWays = 4;
inline constexpr const char* kMemoryWayKeys[kMemoryWays] = {"surface", "camera_reset", "model_atlas", "camera_kept"};
inline constexpr const char* kMemoryWayLabels[kMemoryWays] = {"on the surface", "camera space+reset",
                                                              "model space (atlas)", "camera space, no reset"};

struct CompensationMove {
  markers::Appearance appearance = markers::Appearance::naive;
  std::array<std::vector<double>, kMemoryWays> after;
};

// What a person looks at: per appearance, the crop around the object and the
// labelled captures (target, uncompensated, each case's first iteration, the
// proposed method's last).
struct CompensationPictures {
  markers::Appearance appearance = markers::Appearance::naive;
  cv::Rect crop;
  std::vector<std::pair<std::string, cv::Mat>> images;  // RGB
};

struct CompensationEval {
  double distance_mm = 0;
  double calibration_distance_mm = 0;
  int iterations = 0;
  std::vector<CompensationCase> cases;  // kCompensationVariantCount per appearance, in variant order
  std::vector<Rgb> uncompensated;       // per appearance
  std::vector<TrackedPose> poses;
  std::vector<CompensationMove> moves;
  std::vector<CompensationPictures> pictures;
};

// `rig` is the rig file the appliance reads (`rig_name`, its path, for messages):
// its calibration blocks and measured projection for the stage and the tracker,
// its `virtual:` section for the world.
Result<CompensationEval> evaluate_compensation(const rig::RigFile& rig, const std::string& rig_name,
                                               const CompensationEvalOptions& options);

double mean3(const Rgb& e);

}  // namespace fabmark::eval
