// SPDX-License-Identifier: MIT
// The appliance assembled on the virtual rig, as `fabmark run` and `fabmarkd`
// (with the virtual rig) use it: the cone (or another object) with its evenly
// spread layout moving along a trajectory, the simulated devices, the
// registration and projection stages, and a probe scoring every pose against
// the simulator's ground truth.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/virtual_calibration.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/rig/rig_file.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/sim_devices.hpp"
#include "app/sim/sim_rgb_camera.hpp"

namespace fabmark::cli {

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
  [[nodiscard]] std::size_t count() const { return count_.load(std::memory_order_acquire); }

 private:
  pipeline::PoseStage& inner_;
  const sim::SimRig& sim_;
  const markers::MarkerLayout& layout_;
  std::vector<float> errors_;
  std::atomic<std::size_t> count_{0};
  std::atomic<float> last_error_{-1.0f};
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
  std::string calibration_dir = ".";  // where pixel_map.bin and colour_mixing.bin go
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
  std::unique_ptr<Calibrated> calibration_;
  std::unique_ptr<sim::SimRgbCamera> rgb_;
  std::unique_ptr<pipeline::CompensationStage> compensation_;
  std::unique_ptr<pipeline::Appliance> appliance_;
};

}  // namespace fabmark::cli
