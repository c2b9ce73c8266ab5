// SPDX-License-Identifier: MIT
#include "app/sim/virtual_rig.hpp"

#include <cmath>

namespace fabmark::sim {

namespace {

render::SceneObject printed(render::SceneObject object, const markers::PrintModel& printer) {
  const markers::Appearance appearance = object.appearance();
  const double sigma = object.smoothing_sigma_s();
  return render::SceneObject(object.mesh(), object.layout(), appearance, sigma, printer);
}

}  // namespace

VirtualRig::VirtualRig(rig::VirtualWorld rig, render::SceneObject object)
    : rig_(std::move(rig)),
      object_(printed(std::move(object), rig_.print)),
      surfaces_(3),
      fresh_(3, false),
      motion_(3) {
  // An IR camera sees the markers' IR albedo only: the visible band is not shaded
  // for it (half the supersampled texture reads of its view).
  renderers_.emplace_back(rig_.ir.left, render::MarkerShading{true, 3, false});
  renderers_.emplace_back(rig_.ir.right, render::MarkerShading{true, 3, false});
  renderers_.emplace_back(rig_.rgb);
  imagers_.emplace_back(rig_, geometry::RigidTransform{});
  imagers_.emplace_back(rig_, rig_.ir.right_from_left);
  pose_.t = rig_.working_centre_left;
}

void VirtualRig::set_pose(const geometry::RigidTransform& model_to_left) {
  pose_ = model_to_left;
  moving_ = false;
  std::fill(fresh_.begin(), fresh_.end(), false);
}

std::size_t VirtualRig::add_object(render::SceneObject object, std::function<geometry::RigidTransform(double)> motion) {
  const geometry::RigidTransform at = motion ? motion(time_s_) : pose_;
  others_.push_back({printed(std::move(object), rig_.print), at, std::move(motion), at, at});
  other_surfaces_.resize(surfaces_.size());
  owners_.resize(surfaces_.size());
  starts_.reserve(1 + others_.size());
  ends_.reserve(1 + others_.size());
  std::fill(fresh_.begin(), fresh_.end(), false);
  return others_.size();
}

void VirtualRig::set_pose(std::size_t object, const geometry::RigidTransform& model_to_left) {
  if (object == 0) {
    set_pose(model_to_left);
    return;
  }
  Other& other = others_.at(object - 1);
  other.pose = other.exposure_start = other.exposure_end = model_to_left;
  std::fill(fresh_.begin(), fresh_.end(), false);
}

void VirtualRig::set_exposure(const Trajectory& trajectory, double t_s) {
  set_exposure([&trajectory](double t) { return trajectory.at(t); }, t_s);
}

void VirtualRig::set_occluder(std::optional<Occluder> occluder) {
  occluder_ = std::move(occluder);
  std::fill(fresh_.begin(), fresh_.end(), false);
}

void VirtualRig::set_time(double t_s) {
  time_s_ = t_s;
  bool moved = false;
  for (Other& other : others_) {
    if (!other.motion) continue;
    other.pose = other.motion(t_s);
    moved = true;
  }
  if (occluder_ || moved) std::fill(fresh_.begin(), fresh_.end(), false);
}

void VirtualRig::set_exposure(const std::function<geometry::RigidTransform(double)>& pose_at, double t_s) {
  set_pose(pose_at(t_s));
  set_time(t_s);
  const double half = 0.5e-3 * rig_.ir_exposure_ms;
  if (!(half > 0)) return;
  exposure_start_ = pose_at(t_s - half);
  exposure_end_ = pose_at(t_s + half);
  for (Other& other : others_) {
    if (!other.motion) continue;
    other.exposure_start = other.motion(t_s - half);
    other.exposure_end = other.motion(t_s + half);
  }
  moving_ = true;
}

geometry::RigidTransform VirtualRig::from_left(CameraId camera) const noexcept {
  switch (camera) {
    case CameraId::ir_left: return {};
    case CameraId::ir_right: return rig_.ir.right_from_left;
    case CameraId::rgb: return rig_.rgb_from_left;
  }
  return {};
}

geometry::RigidTransform VirtualRig::model_to(CameraId camera) const noexcept {
  switch (camera) {
    case CameraId::ir_left: return pose_;
    case CameraId::ir_right: return rig_.ir.right_from_left * pose_;
    case CameraId::rgb: return rig_.rgb_from_left * pose_;
  }
  return pose_;
}

const render::SurfaceBuffer& VirtualRig::surface(CameraId camera) {
  const auto c = static_cast<std::size_t>(camera);
  if (!fresh_[c]) {
    renderers_[c].render(object_, model_to(camera), surfaces_[c]);
    if (printed_) printed_->paint(surfaces_[c]);
    if (!others_.empty()) {
      std::vector<std::uint8_t>& owner = owners_[c];
      owner.assign(static_cast<std::size_t>(surfaces_[c].width) * static_cast<std::size_t>(surfaces_[c].height), 0);
      for (std::size_t k = 0; k < others_.size(); ++k) {
        renderers_[c].render(others_[k].object, from_left(camera) * others_[k].pose, other_surfaces_[c]);
        render::take_nearer(other_surfaces_[c], surfaces_[c], owner, static_cast<std::uint8_t>(k + 1));
      }
    }
    if (occluder_) draw_occluder(occluder_->at(time_s_, from_left(camera)), *occluder_, renderers_[c], surfaces_[c]);
    fresh_[c] = true;
  }
  return surfaces_[c];
}

void VirtualRig::set_printed_surface(std::shared_ptr<const PrintedSurface> surface) {
  printed_ = std::move(surface);
  std::fill(fresh_.begin(), fresh_.end(), false);
}

void VirtualRig::render_ir(CameraId camera, bool strobe_lit, std::uint64_t seed, cv::Mat& out) {
  const auto c = static_cast<std::size_t>(camera);
  const render::SurfaceBuffer& view = surface(camera);
  MotionBlur* motion = nullptr;
  if (moving_ && c < motion_.size()) {
    exposure_motion(camera, exposure_start_, exposure_end_);
    motion_[c].measure(view, renderers_[c].camera(), owner(camera), starts_, ends_);
    motion = &motion_[c];
  }
  // Distinct noise streams per camera for the same seed.
  imagers_[c].expose(view, renderers_[c], strobe_lit, seed * 2 + c, out, motion);
}

void VirtualRig::exposure_motion(CameraId camera, const geometry::RigidTransform& start0,
                                 const geometry::RigidTransform& end0) {
  const geometry::RigidTransform to_camera = from_left(camera);
  starts_.clear();
  ends_.clear();
  starts_.push_back(to_camera * start0);
  ends_.push_back(to_camera * end0);
  for (const Other& other : others_) {
    starts_.push_back(to_camera * other.exposure_start);
    ends_.push_back(to_camera * other.exposure_end);
  }
}

MotionBlur* VirtualRig::rgb_motion(const geometry::RigidTransform& start, const geometry::RigidTransform& end,
                                   double start_s, double end_s) {
  const auto c = static_cast<std::size_t>(CameraId::rgb);
  for (Other& other : others_) {
    if (!other.motion) continue;
    other.exposure_start = other.motion(start_s);
    other.exposure_end = other.motion(end_s);
  }
  exposure_motion(CameraId::rgb, start, end);
  motion_[c].measure(surface(CameraId::rgb), renderers_[c].camera(), owner(CameraId::rgb), starts_, ends_);
  return motion_[c].extent_px() > 0.f ? &motion_[c] : nullptr;
}

void VirtualRig::render_ir_pair(bool strobe_lit, std::uint64_t seed, cv::Mat& left, cv::Mat& right) {
  render_ir(CameraId::ir_left, strobe_lit, seed, left);
  render_ir(CameraId::ir_right, strobe_lit, seed, right);
}

void VirtualRig::truth(std::size_t object, GroundTruth& out) {
  const auto& markers = this->object(object).layout().markers;
  const geometry::RigidTransform& pose = this->pose(object);
  out.pose = pose;
  out.markers.resize(markers.size());
  const CameraId cams[2] = {CameraId::ir_left, CameraId::ir_right};
  for (std::size_t m = 0; m < markers.size(); ++m) {
    MarkerTruth& t = out.markers[m];
    t.centre_left = pose.apply(markers[m].centre);
    for (int k = 0; k < 2; ++k) {
      const geometry::RigidTransform to_cam = from_left(cams[k]) * pose;
      const Eigen::Vector3d x = to_cam.apply(markers[m].centre);
      const Eigen::Vector3d n = to_cam.R * markers[m].normal;
      const geometry::PinholeCamera& cam = k == 0 ? rig_.ir.left : rig_.ir.right;
      const auto px = cam.project(x);
      bool visible = px.has_value() && cam.contains(*px, 1.0) && n.dot(x) < 0;
      if (visible) {
        // Occlusion: the surface the pixel sees must be the marker's own.
        const render::SurfaceBuffer& s = surface(cams[k]);
        const int ix = static_cast<int>(std::lround(px->x())), iy = static_cast<int>(std::lround(px->y()));
        const std::size_t i = static_cast<std::size_t>(iy) * s.width + ix;
        visible = s.covered(i) && std::abs(static_cast<double>(s.depth[i]) - x.z()) < 0.02 * markers[m].size + 0.5;
      }
      if (k == 0) {
        t.left_px = px.value_or(Eigen::Vector2d::Zero());
        t.left_visible = visible;
      } else {
        t.right_px = px.value_or(Eigen::Vector2d::Zero());
        t.right_visible = visible;
      }
    }
  }
}

}  // namespace fabmark::sim
