// SPDX-License-Identifier: MIT
// The appliance assembled on the virtual rig, as `fabmark run` and `fabmarkd`
// (with the virtual rig) use it: the cone (or another object) with its evenly
// spread layout moving along a trajectory, the simulated devices, the
// registration and projection stages, and a probe scoring every pose against
// the simulator's ground truth.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/pipeline/appliance.hpp"
#include "app/pipeline/compensation_inputs.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/rig/rig_file.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/sim_devices.hpp"
#include "app/sim/sim_rgb_camera.hpp"

namespace fabmark::eval {

// Wraps the tracker to score each pose against the virtual rig's ground truth:
// mean distance of the layout's markers under the estimated and the true pose.
class TruthProbe final : public pipeline::PoseStage {
 public:
  TruthProbe(pipeline::PoseStage& inner, const sim::SimRig& sim, const markers::MarkerLayout& layout,
             std::size_t max_frames)
      : inner_(inner), sim_(sim), layout_(layout) {
    errors_.assign(max_frames, -1.0f);
  }
  pipeline::PoseSample track(const pipeline::FramePair& frames) override {
    pipeline::PoseSample s = inner_.track(frames);
    const std::size_t i = count_.load(std::memory_order_relaxed);
    if (i < errors_.size()) {
      float e = -1;
      if (s.state == pipeline::TrackState::tracking) {
        const geometry::RigidTransform truth = sim_.pose_at(frames.left.exposure_start_ns), est = s.pose();
        double sum = 0;
        for (const auto& m : layout_.markers) sum += (est.apply(m.centre) - truth.apply(m.centre)).norm();
        e = static_cast<float>(sum / static_cast<double>(std::max<std::size_t>(1, layout_.markers.size())));
        last_error_.store(e, std::memory_order_relaxed);
        if (projection_) score_projection(i, est, truth);
      }
      errors_[i] = e;
      count_.store(i + 1, std::memory_order_release);
    }
    return s;
  }
  [[nodiscard]] std::vector<float> errors() const {
    return {errors_.begin(), errors_.begin() + static_cast<std::ptrdiff_t>(count_.load())};
  }
  [[nodiscard]] float last_error() const { return last_error_.load(std::memory_order_relaxed); }

  // Where the projection lands: the appliance aims each marker's centre through
  // its calibrated projector at the estimated pose; the true projector's ray
  // through that pixel meets the marker's true tangent plane some distance from
  // the true centre (mm on the object), seen by the true RGB camera (px).
  struct ProjectionTruth {
    geometry::PinholeCamera estimated_projector;
    geometry::RigidTransform estimated_projector_from_left;
    geometry::PinholeCamera projector;
    geometry::RigidTransform projector_from_left;
    geometry::PinholeCamera rgb;
    geometry::RigidTransform rgb_from_left;
  };
  void score_projection_with(const ProjectionTruth& truth) {
    projection_ = truth;
    misregistration_mm_.assign(errors_.size(), -1.0f);
    misregistration_px_.assign(errors_.size(), -1.0f);
  }
  // Per frame (in order; -1 where not tracked or not scored).
  [[nodiscard]] std::vector<float> misregistration_mm() const {
    return {misregistration_mm_.begin(), misregistration_mm_.begin() + static_cast<std::ptrdiff_t>(std::min(
                                                                           count_.load(), misregistration_mm_.size()))};
  }
  [[nodiscard]] std::vector<float> misregistration_px() const {
    return {misregistration_px_.begin(), misregistration_px_.begin() + static_cast<std::ptrdiff_t>(std::min(
                                                                           count_.load(), misregistration_px_.size()))};
  }
  [[nodiscard]] std::size_t count() const { return count_.load(std::memory_order_acquire); }

 private:
  void score_projection(std::size_t i, const geometry::RigidTransform& est, const geometry::RigidTransform& truth) {
    const ProjectionTruth& t = *projection_;
    const geometry::RigidTransform left_from_projector = t.projector_from_left.inverse();
    double mm = 0, px = 0;
    int n = 0;
    for (const auto& m : layout_.markers) {
      const Eigen::Vector3d x = truth.apply(m.centre), normal = truth.R * m.normal;
      // Markers lit at more than 60 degrees from their normal are left out: there a
      // pose error of microns slides the light millimetres along the surface, and
      // the detector does not see them either (markers/detector.hpp).
      if (normal.dot((left_from_projector.t - x).normalized()) < 0.5) continue;
      const auto aimed = t.estimated_projector.project(t.estimated_projector_from_left.apply(est.apply(m.centre)));
      if (!aimed) continue;
      const auto ray = t.projector.ray(*aimed);
      if (!ray) continue;
      const Eigen::Vector3d d = left_from_projector.R * *ray, o = left_from_projector.t;
      const double den = normal.dot(d);
      if (std::abs(den) < 1e-9) continue;
      const Eigen::Vector3d y = o + d * (normal.dot(x - o) / den);
      const auto seen = t.rgb.project(t.rgb_from_left.apply(y)), centre = t.rgb.project(t.rgb_from_left.apply(x));
      if (!seen || !centre) continue;
      mm += (y - x).norm();
      px += (*seen - *centre).norm();
      ++n;
    }
    if (n > 0) {
      misregistration_mm_[i] = static_cast<float>(mm / n);
      misregistration_px_[i] = static_cast<float>(px / n);
    }
  }

  pipeline::PoseStage& inner_;
  const sim::SimRig& sim_;
  const markers::MarkerLayout& layout_;
  std::vector<float> errors_;
  std::atomic<std::size_t> count_{0};
  std::atomic<float> last_error_{-1.0f};
  std::optional<ProjectionTruth> projection_;
  std::vector<float> misregistration_mm_, misregistration_px_;
};

struct VirtualApplianceOptions {
  // The rig file: the appliance reads its cameras and projector from the
  // calibration blocks, the simulator renders the `virtual:` world.
  rig::RigFile rig = rig::perfect_rig_file(rig::VirtualWorld::paper_default());
  std::string rig_name = "built-in virtual rig";
  double rate_hz = 0;  // 0: the world's frame rate
  std::string object = "cone";
  std::string layout_path;  // the object's layout file; empty: the evenly spread layout
  markers::Appearance appearance = markers::Appearance::naive;
  double seconds = 10;  // sizes the probe's record; 0 = a record of one hour
  std::uint64_t seed = 1;
  bool real_time = true;
  // Closed-loop compensation in the loop (the RGB camera and the compensator);
  // off: the projector paints cross-hairs on the markers instead.
  bool compensation = false;
};

class VirtualAppliance {
 public:
  static Result<std::unique_ptr<VirtualAppliance>> create(const VirtualApplianceOptions& options,
                                                          const pipeline::ApplianceConfig& config);
  pipeline::Appliance& appliance() noexcept { return *appliance_; }
  sim::SimRig& sim() noexcept { return *sim_; }
  const sim::Scene& scene() const noexcept { return scene_; }
  // The world the simulator renders (truth: for rendering and scoring only).
  const rig::VirtualWorld& world() const noexcept { return world_; }
  // What the appliance estimates with (the rig file's calibration).
  const rig::ApplianceCalibration& calibration() const noexcept { return estimate_; }
  TruthProbe& probe() noexcept { return *probe_; }
  // Null when compensation is off.
  pipeline::CompensationStage* compensation() noexcept { return compensation_.get(); }

 private:
  VirtualAppliance() = default;
  rig::VirtualWorld world_;
  rig::ApplianceCalibration estimate_;
  sim::Scene scene_;
  std::unique_ptr<sim::SimRig> sim_;
  std::unique_ptr<pipeline::RegistrationStage> tracker_;
  std::unique_ptr<TruthProbe> probe_;
  std::unique_ptr<pipeline::CrosshairStage> projection_;
  std::unique_ptr<pipeline::MeasuredProjection> measured_;  // the stage refers to its map
  std::unique_ptr<sim::SimRgbCamera> rgb_;
  std::unique_ptr<pipeline::CompensationStage> compensation_;
  std::unique_ptr<pipeline::Appliance> appliance_;
};

}  // namespace fabmark::eval
