// SPDX-License-Identifier: MIT
// The appliance assembled on the virtual rig, as `fabmark run` and `fabmarkd`
// (with the virtual rig) use it: the cone (or another object) with its evenly
// spread layout moving along a trajectory, the simulated devices, the
// registration and projection stages, and a probe scoring every pose against
// the simulator's ground truth.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/eval/pose_verdict.hpp"
#include "app/pipeline/appliance.hpp"
#include "app/pipeline/compensation_inputs.hpp"
#include "app/pipeline/crosshair_stage.hpp"
#include "app/pipeline/registration_stage.hpp"
#include "app/rig/rig_file.hpp"
#include "app/sim/scene_file.hpp"
#include "app/sim/sim_devices.hpp"
#include "app/sim/sim_rgb_camera.hpp"

namespace fabmark::eval {

// Where the projection lands: the appliance aims each marker's centre through its
// calibrated projector at the estimated pose; the true projector's ray through that
// pixel meets the marker's true tangent plane some distance from the true centre
// (mm on the object), seen by the true RGB camera (px).
struct ProjectionGeometry {
  geometry::PinholeCamera estimated_projector;
  geometry::RigidTransform estimated_projector_from_left;
  geometry::PinholeCamera projector;
  geometry::RigidTransform projector_from_left;
  geometry::PinholeCamera rgb;
  geometry::RigidTransform rgb_from_left;
};
struct Misregistration {
  double mm = -1;  // mean over the scored markers; -1: none scored
  double px = -1;
};
// Markers lit at more than 60 degrees from their normal are left out: there a pose
// error of microns slides the light millimetres along the surface, and the
// detector does not see them either (markers/detector.hpp).
Misregistration misregistration(const ProjectionGeometry& g, const markers::MarkerLayout& layout,
                                const geometry::RigidTransform& estimated, const geometry::RigidTransform& truth);

// Wraps the tracker to score each pose against the virtual rig's ground truth at
// its exposure: mean distance of the layout's markers under the estimated and the
// true pose, and (with a ProjectionGeometry) the misregistration a projection with
// it would have if shown at that instant.
class TruthProbe final : public pipeline::PoseStage {
 public:
  using ProjectionTruth = ProjectionGeometry;
  TruthProbe(pipeline::PoseStage& inner, const sim::SimRig& sim, const markers::MarkerLayout& layout,
             std::size_t max_frames)
      : inner_(inner), sim_(sim), layout_(layout) {
    errors_.assign(max_frames, -1.0f);
  }
  pipeline::PoseSample track(const pipeline::FramePair& frames) override {
    const pipeline::PoseSample s = inner_.track(frames);
    record(s, frames);
    return s;
  }
  [[nodiscard]] std::size_t objects() const noexcept override { return inner_.objects(); }
  void track_objects(const pipeline::FramePair& frames, std::span<pipeline::PoseSample> out) override {
    inner_.track_objects(frames, out);
    record(out[0], frames);
    for (std::size_t k = 1; k < out.size() && k - 1 < further_.size(); ++k) {
      FurtherObject& o = further_[k - 1];
      ++o.score.frames;
      if (out[k].state != pipeline::TrackState::tracking) continue;
      const double e = mean_marker_error(*o.layout, out[k].pose(), o.truth_at(frames.left.exposure_start_ns));
      if (e > kWrongPoseMm) {
        ++o.score.wrong;
        continue;
      }
      ++o.score.tracked;
      o.score.error_sum_mm += e;
    }
  }
  // Objects 1, 2, ... of a loop that tracks several: each one's layout and true
  // pose at a time; before run(). Their poses are scored as the first's, by the
  // mean marker error (over kWrongPoseMm: wrong).
  struct ObjectScore {
    std::uint64_t frames = 0, tracked = 0, wrong = 0;
    double error_sum_mm = 0;
  };
  void score_further(const std::vector<const markers::MarkerLayout*>& layouts,
                     std::vector<std::function<geometry::RigidTransform(MonoNs)>> truth_at) {
    further_.clear();
    for (std::size_t k = 0; k < layouts.size() && k < truth_at.size(); ++k)
      further_.push_back({layouts[k], std::move(truth_at[k]), {}});
  }
  // Read after the loop stopped.
  [[nodiscard]] std::vector<ObjectScore> further_scores() const {
    std::vector<ObjectScore> out;
    for (const FurtherObject& o : further_) out.push_back(o.score);
    return out;
  }
  [[nodiscard]] std::vector<float> errors() const {
    return {errors_.begin(), errors_.begin() + static_cast<std::ptrdiff_t>(count_.load())};
  }
  [[nodiscard]] float last_error() const { return last_error_.load(std::memory_order_relaxed); }

  void score_projection_with(const ProjectionGeometry& truth) {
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
  struct FurtherObject {
    const markers::MarkerLayout* layout;
    std::function<geometry::RigidTransform(MonoNs)> truth_at;
    ObjectScore score;
  };
  static double mean_marker_error(const markers::MarkerLayout& layout, const geometry::RigidTransform& est,
                                  const geometry::RigidTransform& truth) {
    double sum = 0;
    for (const auto& m : layout.markers) sum += (est.apply(m.centre) - truth.apply(m.centre)).norm();
    return sum / static_cast<double>(std::max<std::size_t>(1, layout.markers.size()));
  }
  void record(const pipeline::PoseSample& s, const pipeline::FramePair& frames) {
    const std::size_t i = count_.load(std::memory_order_relaxed);
    if (i >= errors_.size()) return;
    float e = -1;
    if (s.state == pipeline::TrackState::tracking) {
      const geometry::RigidTransform truth = sim_.pose_at(frames.left.exposure_start_ns), est = s.pose();
      e = static_cast<float>(mean_marker_error(layout_, est, truth));
      last_error_.store(e, std::memory_order_relaxed);
      if (projection_) {
        const Misregistration m = misregistration(*projection_, layout_, est, truth);
        misregistration_mm_[i] = static_cast<float>(m.mm);
        misregistration_px_[i] = static_cast<float>(m.px);
      }
    }
    errors_[i] = e;
    count_.store(i + 1, std::memory_order_release);
  }

  pipeline::PoseStage& inner_;
  const sim::SimRig& sim_;
  const markers::MarkerLayout& layout_;
  std::vector<float> errors_;
  std::atomic<std::size_t> count_{0};
  std::atomic<float> last_error_{-1.0f};
  std::optional<ProjectionGeometry> projection_;
  std::vector<float> misregistration_mm_, misregistration_px_;
  std::vector<FurtherObject> further_;  // sized before run(); the loop only writes their scores
};

// Scores each projected frame when it is shown (the middle of the period the loop
// shows it for, PoseSample::display_ns) against the truth at that instant: the
// misregistration of the pose the projection stage was given (the prediction, if
// the loop predicts) and of the tracker's pose as measured (no prediction). It
// wraps both stages of the loop, the tracker to keep the measured pose.
class PhotonProbe final : public pipeline::PoseStage, public pipeline::ProjectionStage {
 public:
  using TruthAt = std::function<geometry::RigidTransform(MonoNs)>;  // model -> IR-left at a time
  PhotonProbe(pipeline::PoseStage& tracker, pipeline::ProjectionStage& projection, TruthAt truth_at,
              const markers::MarkerLayout& layout, const ProjectionGeometry& geometry, std::size_t max_frames)
      : tracker_(tracker),
        projection_(projection),
        truth_at_(std::move(truth_at)),
        layout_(layout),
        geometry_(geometry) {
    given_mm_.assign(max_frames, -1.0f);
    measured_mm_.assign(max_frames, -1.0f);
    exposure_mm_.assign(max_frames, -1.0f);
  }
  pipeline::PoseSample track(const pipeline::FramePair& frames) override {
    const pipeline::PoseSample s = tracker_.track(frames);
    if (s.state == pipeline::TrackState::tracking) last_tracked_ = s;
    return s;
  }
  [[nodiscard]] std::size_t objects() const noexcept override { return tracker_.objects(); }
  void track_objects(const pipeline::FramePair& frames, std::span<pipeline::PoseSample> out) override {
    tracker_.track_objects(frames, out);
    if (out[0].state == pipeline::TrackState::tracking) last_tracked_ = out[0];
  }
  void project(const pipeline::PoseSample& pose, bool neutral, const hal::BackBuffer& out) override {
    score(pose, neutral);
    projection_.project(pose, neutral, out);
    if (score_frame_) score_frame_(pose, out);
  }
  // Several objects: the first is scored, all are drawn.
  void project_objects(std::span<const pipeline::PoseSample> poses, bool neutral, const hal::BackBuffer& out) override {
    score(poses[0], neutral);
    projection_.project_objects(poses, neutral, out);
    if (score_frame_) score_frame_(poses[0], out);
  }
  void observe(const hal::FrameView& rgb) override { projection_.observe(rgb); }
  void presented(MonoNs vblank_ns) override { projection_.presented(vblank_ns); }
  // Called with each frame the projection stage wrote and the pose it was drawn
  // for (an evaluation's own scoring of what was projected); before run().
  void score_frames_with(std::function<void(const pipeline::PoseSample&, const hal::BackBuffer&)> score) {
    score_frame_ = std::move(score);
  }

  // Per presented frame from the first with a pose, in order (-1: neutral, or not scored).
  [[nodiscard]] std::vector<float> photon_mm() const { return upto(measured_mm_); }
  [[nodiscard]] std::vector<float> photon_predicted_mm() const { return upto(given_mm_); }
  // The measured pose of each shown frame against the truth at its own exposure.
  [[nodiscard]] std::vector<float> exposure_mm() const { return upto(exposure_mm_); }

 private:
  void score(const pipeline::PoseSample& pose, bool neutral) {
    const std::size_t i = count_.load(std::memory_order_relaxed);
    const bool scored = !neutral && pose.display_ns != 0 &&
                        (pose.state == pipeline::TrackState::tracking || pose.state == pipeline::TrackState::held);
    // The record starts at the first frame with a pose: a loop that is not paced
    // (real_time off) on a loaded machine presents many frames before its first
    // IR pair is tracked, and a record filled with those would score nothing.
    if (i < given_mm_.size() && (scored || i > 0)) {
      if (scored) {
        const geometry::RigidTransform truth = truth_at_(pose.display_ns);
        // A predicted pose came from the last tracked one (tracking or held).
        const pipeline::PoseSample& as_measured = pose.predicted ? last_tracked_ : pose;
        given_mm_[i] = static_cast<float>(misregistration(geometry_, layout_, pose.pose(), truth).mm);
        // Unpredicted, the pose given is the pose measured: one scoring does for both.
        measured_mm_[i] = pose.predicted
                              ? static_cast<float>(misregistration(geometry_, layout_, as_measured.pose(), truth).mm)
                              : given_mm_[i];
        exposure_mm_[i] = static_cast<float>(
            misregistration(geometry_, layout_, as_measured.pose(), truth_at_(as_measured.exposure_ns)).mm);
      }
      count_.store(i + 1, std::memory_order_release);
    }
  }
  [[nodiscard]] std::vector<float> upto(const std::vector<float>& v) const {
    return {v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(count_.load(), v.size()))};
  }
  pipeline::PoseStage& tracker_;
  pipeline::ProjectionStage& projection_;
  TruthAt truth_at_;
  const markers::MarkerLayout& layout_;
  ProjectionGeometry geometry_;
  pipeline::PoseSample last_tracked_;
  std::function<void(const pipeline::PoseSample&, const hal::BackBuffer&)> score_frame_;
  std::vector<float> given_mm_, measured_mm_, exposure_mm_;
  std::atomic<std::size_t> count_{0};
};

// The mean of the values >= 0 (the frames that were scored); -1 if none.
double mean_scored(const std::vector<float>& values);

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
  compensation::SurfaceTexture texture;                    // what the compensation shows on the object
  std::shared_ptr<compensation::TextureLibrary> textures;  // the images texture.image names (null: none)
  // The object's motion: 0 keeps the default sway (peak about 25 mm/s, 14 deg/s);
  // else a faster oscillation whose centre peaks at this speed, spinning at `spin_deg_s`.
  double speed_mm_s = 0;
  double spin_deg_s = 0;
  // A hand in the way (sim/occluder.hpp), seen by every simulated camera; none by
  // default. Or, without one, a forearm of this radius sweeping across the object
  // 150 mm in front of it (sim::sweeping_forearm; 0: none).
  std::optional<sim::Occluder> occluder;
  double hand_radius_mm = 0;
  // The compensation's occlusion mask (CompensatorOptions::occlusion_spread): as
  // the appliance ships it (off) when negative, else this spread (0: off).
  float occlusion_spread = -1;
  // Further printed objects in view at once (beyond the paper's one): each a layout
  // file whose `mesh` names its object. With one, the two stand side by side; with
  // two or three, in two rows; each sways on its own. The loop tracks them all
  // (pipeline::ObjectsRegistrationStage: one detection per pair, each ring given
  // to one object) and paints cross-hairs on each, or compensates each in the
  // same frame. At most pipeline::kMaxObjects - 1.
  std::vector<std::string> further_layouts;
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
  PhotonProbe& photon() noexcept { return *photon_; }
  // The projection's geometry, estimated and true (for scoring misregistration).
  [[nodiscard]] ProjectionGeometry projection_geometry() const noexcept;
  // Null when compensation is off.
  pipeline::CompensationStage* compensation() noexcept { return compensation_.get(); }
  // What calibration measured for it (the pixel map, V and E); null when off.
  const pipeline::MeasuredProjection* measured() const noexcept { return measured_.get(); }
  // Every object's layout, the first (scene().layout) first.
  [[nodiscard]] const std::vector<markers::MarkerLayout>& layouts() const noexcept { return layouts_; }
  // Objects 1, 2, ...: what they are (their layout files' `mesh`), their meshes,
  // and where further object k (0 = object 1) truly is at a time (truth: scoring
  // and the report's pictures only).
  [[nodiscard]] const std::vector<std::string>& further_objects() const noexcept { return further_objects_; }
  [[nodiscard]] const std::vector<geometry::TriangleMesh>& further_meshes() const noexcept { return further_meshes_; }
  [[nodiscard]] geometry::RigidTransform further_pose_at(std::size_t k, MonoNs t) const {
    return further_trajectories_.at(k).at(static_cast<double>(t - sim_->timing().start_ns) * 1e-9);
  }

 private:
  VirtualAppliance() = default;
  rig::VirtualWorld world_;
  rig::ApplianceCalibration estimate_;
  sim::Scene scene_;
  std::unique_ptr<sim::SimRig> sim_;
  std::unique_ptr<pipeline::RegistrationStage> tracker_;
  std::unique_ptr<pipeline::ObjectsRegistrationStage> objects_tracker_;  // with further objects
  std::vector<markers::MarkerLayout> layouts_;
  std::vector<std::string> further_objects_;
  std::vector<geometry::TriangleMesh> further_meshes_;
  std::vector<sim::Trajectory> further_trajectories_;
  std::unique_ptr<TruthProbe> probe_;
  std::unique_ptr<PhotonProbe> photon_;
  std::unique_ptr<pipeline::CrosshairStage> projection_;
  std::unique_ptr<pipeline::MeasuredProjection> measured_;  // the stage refers to its map
  std::unique_ptr<sim::SimRgbCamera> rgb_;
  std::unique_ptr<pipeline::CompensationStage> compensation_;
  std::unique_ptr<pipeline::Appliance> appliance_;
};

}  // namespace fabmark::eval
