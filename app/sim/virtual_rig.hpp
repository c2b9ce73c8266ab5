// SPDX-License-Identifier: MIT
// The virtual rig: renders what the rig's cameras would see of one object at a
// pose, with ground truth. This is the algorithms' view of the simulator (images
// and truth); sim_devices.hpp puts the HAL interfaces on top of it.
#pragma once

#include <functional>
#include <memory>
#include <span>

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "app/geometry/rigid_transform.hpp"
#include "app/render/scene_object.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/render/surface_renderer.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/ir_imager.hpp"
#include "app/sim/motion_blur.hpp"
#include "app/sim/occluder.hpp"
#include "app/sim/printed_surface.hpp"
#include "app/sim/trajectory.hpp"

namespace fabmark::sim {

enum class CameraId { ir_left = 0, ir_right = 1, rgb = 2 };

struct MarkerTruth {
  Eigen::Vector3d centre_left = Eigen::Vector3d::Zero();  // marker centre, IR-left frame, mm
  Eigen::Vector2d left_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d right_px = Eigen::Vector2d::Zero();
  bool left_visible = false;  // in the image, facing the camera and not occluded
  bool right_visible = false;
};

struct GroundTruth {
  geometry::RigidTransform pose;  // model -> IR-left
  std::vector<MarkerTruth> markers;
};

class VirtualRig {
 public:
  // The object as the world's printer printed it: `object` is re-made with
  // rig.print (its own printer, normally the nominal one, is replaced), so the
  // appliance's nominal SceneObject and the simulator's truth can differ.
  VirtualRig(rig::VirtualWorld rig, render::SceneObject object);

  // The object stands still at this pose (no motion blur).
  void set_pose(const geometry::RigidTransform& model_to_left);

  // Several printed objects in view at once: a further object, printed by the
  // world's printer like the first, drawn into every camera's view where it is
  // nearer than the others (the printed surface of set_printed_surface is the
  // first object's alone). With `motion` (its pose, model -> IR-left, at a time in
  // seconds) it follows that at the time set_exposure() or set_time() gives, and
  // set_exposure() blurs it along its own motion; without, it stands still at
  // set_pose(k, ...). Returns its index; the first object is 0.
  std::size_t add_object(render::SceneObject object, std::function<geometry::RigidTransform(double)> motion = {});
  [[nodiscard]] std::size_t object_count() const noexcept { return 1 + others_.size(); }
  void set_pose(std::size_t object, const geometry::RigidTransform& model_to_left);
  [[nodiscard]] const geometry::RigidTransform& pose(std::size_t object) const noexcept {
    return object == 0 ? pose_ : others_[object - 1].pose;
  }
  [[nodiscard]] const render::SceneObject& object(std::size_t object) const noexcept {
    return object == 0 ? object_ : others_[object - 1].object;
  }
  // The object follows `trajectory` through an IR exposure of rig().ir_exposure_ms
  // centred on time t (the frame's timestamp stands for the middle of the strobe
  // pulse): pose() is the trajectory at t, the IR images carry the motion blur from
  // t - T/2 to t + T/2. The RGB camera's rendering (surface()) is at pose().
  void set_exposure(const Trajectory& trajectory, double t_s);
  // The same for any motion: the object's pose (model -> IR-left) at a time, seconds.
  void set_exposure(const std::function<geometry::RigidTransform(double)>& pose_at, double t_s);
  [[nodiscard]] const geometry::RigidTransform& pose() const noexcept { return pose_; }
  // Whether the IR images carry the motion over the exposure (set_exposure) or not (set_pose).
  [[nodiscard]] bool moving() const noexcept { return moving_; }

  // A hand in the way (occluder.hpp), drawn into every camera's view where it is
  // nearer than the object, at the time set_exposure() or set_time() gave;
  // nullopt: none (the default).
  void set_occluder(std::optional<Occluder> occluder);
  [[nodiscard]] const std::optional<Occluder>& occluder() const noexcept { return occluder_; }
  // The occluder's time, seconds, for set_pose() (set_exposure() sets it too).
  void set_time(double t_s);

  // Renders the object's surface from a printable file's colours (printed_surface.hpp)
  // instead of its layout's markers; null: the markers again. `surface` must be of
  // this rig's mesh.
  void set_printed_surface(std::shared_ptr<const PrintedSurface> surface);

  // The G-buffer of one camera at the current pose (rendered on first use).
  const render::SurfaceBuffer& surface(CameraId camera);
  // The IR image one camera records; `seed` selects the noise realisation.
  void render_ir(CameraId camera, bool strobe_lit, std::uint64_t seed, cv::Mat& out);
  void render_ir_pair(bool strobe_lit, std::uint64_t seed, cv::Mat& left, cv::Mat& right);
  // The RGB camera's motion blur over an exposure that began at `start` and ended
  // at `end` (model -> IR-left), measured on surface(rgb) at the current pose (the
  // exposure's middle), for RgbCapture::capture; null when nothing moved. Further
  // objects with a motion move along it from `start_s` to `end_s` (seconds).
  MotionBlur* rgb_motion(const geometry::RigidTransform& start, const geometry::RigidTransform& end, double start_s = 0,
                         double end_s = 0);
  // Which object each pixel of surface(camera) shows (0 where it shows the first
  // or nothing); empty with one object.
  [[nodiscard]] std::span<const std::uint8_t> owner(CameraId camera) const noexcept {
    return owners_.empty() ? std::span<const std::uint8_t>() : owners_[static_cast<std::size_t>(camera)];
  }

  // Fills `out` (resized only when the layout grew); visibility needs the IR surfaces.
  void truth(GroundTruth& out) { truth(0, out); }
  // The same for object k of object_count().
  void truth(std::size_t object, GroundTruth& out);

  [[nodiscard]] const rig::VirtualWorld& rig() const noexcept { return rig_; }
  [[nodiscard]] const render::SceneObject& object() const noexcept { return object_; }
  [[nodiscard]] const render::SurfaceRenderer& renderer(CameraId camera) const noexcept {
    return renderers_[static_cast<int>(camera)];
  }
  // Model -> camera for any of the three cameras at the current pose.
  [[nodiscard]] geometry::RigidTransform model_to(CameraId camera) const noexcept;
  // IR-left -> camera.
  [[nodiscard]] geometry::RigidTransform from_left(CameraId camera) const noexcept;

 private:
  rig::VirtualWorld rig_;
  render::SceneObject object_;
  geometry::RigidTransform pose_;
  std::vector<render::SurfaceRenderer> renderers_;
  std::vector<render::SurfaceBuffer> surfaces_;
  std::vector<bool> fresh_;
  std::vector<IrImager> imagers_;
  std::vector<MotionBlur> motion_;  // per camera (CameraId order)
  std::shared_ptr<const PrintedSurface> printed_;
  bool moving_ = false;
  geometry::RigidTransform exposure_start_, exposure_end_;  // model -> IR-left
  std::optional<Occluder> occluder_;
  double time_s_ = 0;
  struct Other {
    render::SceneObject object;
    geometry::RigidTransform pose;  // model -> IR-left
    std::function<geometry::RigidTransform(double)> motion;
    geometry::RigidTransform exposure_start, exposure_end;  // set_exposure(): model -> IR-left
  };
  // Every object's motion over the exposure, model -> `camera`, into starts_/ends_.
  void exposure_motion(CameraId camera, const geometry::RigidTransform& start0, const geometry::RigidTransform& end0);
  std::vector<Other> others_;
  std::vector<render::SurfaceBuffer> other_surfaces_;    // per camera: one further object rendered alone
  std::vector<std::vector<std::uint8_t>> owners_;        // per camera: which object each pixel shows
  std::vector<geometry::RigidTransform> starts_, ends_;  // exposure_motion()'s
};

}  // namespace fabmark::sim
