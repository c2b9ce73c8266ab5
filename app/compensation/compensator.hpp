// SPDX-License-Identifier: MIT
// The closed-loop radiometric compensation of paper section 3.4, per projector
// pixel and independent per pixel. Each step takes the RGB camera's capture of the
// previous projection, updates the reflectance A (eq. (4)), and computes the next
// projection for the target C:
//   previous (Fujii et al.):  P = V^-1 (A^-1 C - E)                    eq. (3)
//   proposed:                 P = (d(t) / d)^2 V^-1 (A^-1 C - E)       eq. (5)
// with d the calibration distance of the pixel and d(t) the surface's distance
// from the model at the current pose. Guards the paper leaves implicit: P clamped
// to the projector's range; A estimated against the light actually projected, so a
// clamped P does not corrupt it; A bounded per step and overall; saturated captures
// only raise A; unlit pixels keep A; A reset (or fetched from the reflectance
// atlas) where the surface under a pixel changed.
//
// Set-up allocates every buffer; step() allocates nothing and computes only the
// projector pixels inside the region of interest (the model's silhouette bounds)
// that lie between a row's first and last surface pixel, now or at the last step.
// The per-pixel arithmetic is step_kernel.hpp: branch-free, on vectors of pixels.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/compensation/colour_mixing.hpp"
#include "app/compensation/column_span.hpp"
#include "app/compensation/pixel_map.hpp"
#include "app/compensation/reflectance_atlas.hpp"
#include "app/compensation/step_kernel.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

enum class Method { previous, proposed };
const char* to_string(Method m) noexcept;

struct CompensatorOptions {
  Method method = Method::proposed;
  float initial_reflectance = 1.f;  // A(0): unknown surface, assumed white (paper section 4.3)
  float min_reflectance = 0.02f;    // A below this makes A^-1 C explode for no visible gain
  float max_reflectance = 4.f;      // the previous method's A absorbs (d / d(t))^2 too
  float max_step_ratio = 4.f;       // one capture changes A by at most this factor
  int saturation_level = 254;       // a capture channel at or above this is clipped
  float min_radiance = 1.f / 255;   // predicted light below one level: A not observable
  // Beyond eq. (5): also divide P by the Lambertian foreshortening cos(theta(t)) /
  // cos(theta_calibration) from the model's normals (CompensationFrame::cos_incidence),
  // instead of leaving it for A to learn in the first iterations. Proposed method only.
  bool foreshortening = false;
  float min_cos = 0.15f;  // grazing surfaces: no more than 1 / min_cos of extra light
  // Beyond the paper (its section 5: occlusion), with a surface memory: a capture
  // whose colour the model does not predict is something in front of the object
  // (a hand). learn() measures A = C / L per channel against the A it holds; where
  // the three ratios spread by more than this factor (largest over smallest, each
  // ratio with 0.02 added above and below so a dark or unlit channel cannot spread
  // them) the pixel is not learnt from, and step() keeps its projector pixel black
  // for occlusion_hold_steps. Brightness alone is no cue (a hand nearer the
  // projector than the object gets more light and reflects less), colour is: the
  // inverse-square law and the lens's fall-off scale the channels alike, while
  // skin's reflectance nearly doubles from blue to red (0.30 to 0.55) and the
  // print is grey or white. Only where A was learnt before (A(0) is grey, a print
  // need not be): a hand in place from the first frame is learnt as the surface.
  // A grey occluder goes unseen. 0: off.
  float occlusion_spread = 0.f;
  int occlusion_hold_steps = 30;  // 0.5 s at 60 Hz: a masked pixel shows only room light to test by
};

// One frame's inputs, all in RGB-camera pixels and RGB channel order.
struct CompensationFrame {
  cv::Mat capture;        // CV_8UC3: the capture of the previous step's projection; empty = none yet
  cv::Mat target;         // CV_8UC3: C, the appearance wanted in the camera
  cv::Mat distance_mm;    // CV_32F: d(t) from the model at the pose; <= 0 or inf where no surface
  cv::Mat surface_key;    // CV_32S (surface_key()); empty = the surface never changes; 0 = none
  cv::Rect roi;           // projector pixels to compute; empty = the whole frame
  cv::Mat cos_incidence;  // CV_32F: dot(normal, -ray) from the model; only with options.foreshortening
  // Optional, one per projector row: the columns that can have a surface (at least
  // the hull of the row's surface pixels; surface_roi() fills it while it finds
  // the roi). Empty = the step finds each row's hull itself by scanning in from
  // the roi's sides, which costs it about a sixth of its time on the cone.
  std::span<const ColumnSpan> rows;
  // Optional CV_32F: the printed reflectance under each pixel relative to the
  // object's base material (markers below 1), rendered from the model's texture at
  // the pose. Where a surface is new to a pixel A starts at A(0) times this instead
  // of A(0): the loop does not have to discover markers it printed itself.
  cv::Mat reflectance_prior;
};

// One capture for learning A on the surface (Compensator::learn): what the RGB
// camera saw, the model rendered at the pose the object had during the exposure,
// and the projector frame(s) on screen then. All in RGB-camera pixels but `shown`.
struct Observation {
  cv::Mat capture;            // CV_8UC3 RGB
  cv::Mat distance_mm;        // CV_32F, as CompensationFrame
  cv::Mat surface_key;        // CV_32S, the keys the surface memory is indexed by
  cv::Mat cos_incidence;      // CV_32F, with options.foreshortening
  cv::Mat reflectance_prior;  // CV_32F or empty, as CompensationFrame
  cv::Rect roi;               // projector pixels to visit; empty = the whole frame
  // The projector frames (CV_8UC3 RGB, linear light, as step() wrote them) on
  // screen during the exposure, and the share of the exposure the first was shown
  // (an exposure not aligned with the vblank straddles two); shown[1] may be empty.
  cv::Mat shown[2];
  float first_share = 1.f;
};

struct LearnStats {
  int observed = 0;   // surface pixels whose A was estimated
  int occluded = 0;   // ... whose colour the model did not predict (options.occlusion_spread): not learnt
  int saturated = 0;  // ... with a clipped channel (A only raised)
  int unlit = 0;      // surface pixels the projection did not reach (A kept)
  int dropped = 0;    // estimates the surface memory had no room for
};

struct StepStats {
  int lit = 0;        // projector pixels on the surface
  int clamped = 0;    // ... whose P left [0, 1] in some channel
  int saturated = 0;  // ... whose capture was clipped
  int reset = 0;      // ... whose surface changed since the previous step
  int masked = 0;     // projector pixels kept black for an occlusion learn() saw
};

class Compensator {
 public:
  static Result<Compensator> create(const PixelMap& map, const ColourMixing& mixing, const CompensatorOptions& options);

  // Writes the projector frame (CV_8UC3, RGB, projector size, allocated by the
  // caller) inside frame.roi and black where the previous step lit and this one
  // does not. Allocation-free.
  Status step(const CompensationFrame& frame, cv::Mat& projector_rgb, StepStats& stats) noexcept;
  // Per projector row, the columns the last step may have lit: every pixel of its
  // output outside them is black, so a caller copying the frame (to a scan-out
  // buffer, a history) need only copy these and black what it copied last time.
  [[nodiscard]] std::span<const ColumnSpan> lit_rows() const noexcept { return lit_; }

  // Keeps A in model-space voxels (surface keys) as well; nullptr = camera space only.
  void set_atlas(ReflectanceAtlas* atlas) noexcept { atlas_ = atlas; }
  // Holds A on the surface only: step() learns nothing from a capture (give it
  // none) and takes each pixel's A from `memory` (by the frame's surface key, as
  // A(0) times the printed prior times the stored ratio), and learn() estimates A
  // from a capture paired with the projection that was on screen during its
  // exposure and the pose of that moment. Camera latency and a moving object then
  // never attribute a capture to the wrong surface point. nullptr = off.
  void set_surface_memory(ReflectanceAtlas* memory) noexcept { surface_ = memory; }
  // Eq. (4) on the surface: A = C / L per channel at every surface pixel of the
  // observation, L = (d / d(t))^2 V P + E the light of the frame(s) shown, with
  // the step's guards (per-step ratio, bounds, clipped captures only raise A,
  // unlit channels keep A); stored as A / (A(0) prior) under the pixel's key.
  // Needs set_surface_memory. Allocation-free.
  Status learn(const Observation& observation, LearnStats& stats) noexcept;
  void reset() noexcept;
  [[nodiscard]] const CompensatorOptions& options() const noexcept { return options_; }
  void set_method(Method m) noexcept { options_.method = m; }
  // The kernel instantiation the step runs (default kernel::best_path()); false if
  // this build or CPU lacks it. For tests and benchmarks: every path gives the same bits.
  bool set_kernel_path(kernel::Path path) noexcept {
    if (!kernel::available(path)) return false;
    path_ = path;
    return true;
  }
  // A at a projector pixel (RGB), for inspection and tests.
  [[nodiscard]] Eigen::Vector3f reflectance(int projector_index) const noexcept;

 private:
  // Projector pixels with a calibrated camera pixel are numbered in row-major order
  // ("compact" indices); a row's compact pixels form runs of consecutive x. Model
  // and state are blocks of kernel::kLanes compact pixels, so a step streams two
  // arrays and the arithmetic runs on whole vectors (step_kernel.hpp).
  struct Run {
    int x0 = 0, x1 = 0;     // projector columns [x0, x1)
    std::size_t first = 0;  // compact index of x0
  };
  using Span = ColumnSpan;
  static constexpr std::size_t kAtlasStride = 8;

  Compensator() = default;
  Status check(const CompensationFrame& frame, const cv::Mat& projector_rgb) const noexcept;
  [[nodiscard]] float fixed_initial_reflectance() const noexcept;
  void process(const CompensationFrame& frame, const kernel::StepConstants& k, std::size_t first, int count, int y,
               int x, std::uint8_t* row, kernel::Tile& tile, kernel::Counts& counts) noexcept;
  [[nodiscard]] Span surface_span(const CompensationFrame& frame, int y, int x0, int x1) const noexcept;
  void forget(int y, int x0, int x1) noexcept;
  void gather(const CompensationFrame& frame, std::size_t first, int count, kernel::Tile& tile) const noexcept;
  void surface_fetch(const kernel::StepConstants& k, std::size_t first, int count, kernel::Tile& tile) noexcept;
  void atlas_fixup(const kernel::StepConstants& k, std::size_t first, int count, std::size_t projector_first,
                   kernel::Tile& tile, kernel::Counts& counts) noexcept;

  CompensatorOptions options_;
  int projector_width_ = 0, projector_height_ = 0;
  int camera_width_ = 0, camera_height_ = 0;
  float matrix_scale_ = 1;    // int16 = value * matrix_scale_
  float plane_distance_ = 0;  // the calibration plane's depth: cos on the plane = plane / distance
  std::vector<Run> runs_;
  std::vector<std::size_t> row_runs_;               // runs of row y: [row_runs_[y], row_runs_[y + 1])
  std::vector<std::int32_t> camera_;                // compact pixel -> camera pixel
  std::vector<std::int32_t> compact_of_projector_;  // -1 = no calibrated camera pixel
  std::vector<kernel::ModelBlock> model_;
  std::vector<kernel::StateBlock> state_;
  // Per projector row, the columns that may hold a pixel lit by the last step (the
  // hull of its surface pixels): a step visits the hull of this and the current
  // surface, not the whole region of interest.
  std::vector<Span> lit_;
  // Occlusion masks (options_.occlusion_spread): per projector pixel the step up
  // to which it stays black, and the pixels masked now (a list, so a step visits
  // only those). Sized at creation.
  std::vector<std::uint32_t> masked_until_;
  std::vector<std::int32_t> masked_;
  std::size_t masked_count_ = 0;
  void mask(std::size_t projector_index) noexcept;
  void apply_masks(cv::Mat& projector_rgb) noexcept;
  ReflectanceAtlas* atlas_ = nullptr;
  ReflectanceAtlas* surface_ = nullptr;  // ratios A / (A(0) prior), set_surface_memory
  std::size_t step_count_ = 0;
  kernel::Path path_ = kernel::Path::portable;
};

}  // namespace fabmark::compensation
