// SPDX-License-Identifier: MIT
#include "app/eval/virtual_appliance.hpp"

#include <cmath>
#include <numbers>

#include "app/markers/layout_io.hpp"
#include "app/markers/spread.hpp"

namespace fabmark::eval {

Misregistration misregistration(const ProjectionGeometry& g, const markers::MarkerLayout& layout,
                                const geometry::RigidTransform& estimated, const geometry::RigidTransform& truth) {
  const geometry::RigidTransform left_from_projector = g.projector_from_left.inverse();
  double mm = 0, px = 0;
  int n = 0;
  for (const auto& m : layout.markers) {
    const Eigen::Vector3d x = truth.apply(m.centre), normal = truth.R * m.normal;
    if (normal.dot((left_from_projector.t - x).normalized()) < 0.5) continue;  // lit at more than 60 degrees
    const auto aimed = g.estimated_projector.project(g.estimated_projector_from_left.apply(estimated.apply(m.centre)));
    if (!aimed) continue;
    const auto ray = g.projector.ray(*aimed);
    if (!ray) continue;
    const Eigen::Vector3d d = left_from_projector.R * *ray, o = left_from_projector.t;
    const double den = normal.dot(d);
    if (std::abs(den) < 1e-9) continue;
    const Eigen::Vector3d y = o + d * (normal.dot(x - o) / den);
    const auto seen = g.rgb.project(g.rgb_from_left.apply(y)), centre = g.rgb.project(g.rgb_from_left.apply(x));
    if (!seen || !centre) continue;
    mm += (y - x).norm();
    px += (*seen - *centre).norm();
    ++n;
  }
  if (n == 0) return {};
  return {mm / n, px / n};
}

double mean_scored(const std::vector<float>& values) {
  double total = 0;
  int count = 0;
  for (const float x : values) {
    if (x >= 0) total += x, ++count;
  }
  return count > 0 ? total / count : -1.0;
}

ProjectionGeometry VirtualAppliance::projection_geometry() const noexcept {
  return {estimate_.projector, estimate_.projector_from_left, world_.projector, world_.rgb_from_left,
          world_.rgb,          world_.rgb_from_left};
}

Result<std::unique_ptr<VirtualAppliance>> VirtualAppliance::create(const VirtualApplianceOptions& options,
                                                                   const pipeline::ApplianceConfig& config) {
  std::unique_ptr<VirtualAppliance> v(new VirtualAppliance());
  v->world_ = rig::virtual_world(options.rig);
  if (options.rate_hz > 0) v->world_.frame_rate_hz = options.rate_hz;
  auto estimate = rig::appliance_calibration(options.rig, options.rig_name);
  if (!estimate) return estimate.status();
  v->estimate_ = *estimate;
  const rig::VirtualWorld& world = v->world_;
  const rig::ApplianceCalibration& cal = v->estimate_;
  if (cal.projector.width != world.projector.width || cal.projector.height != world.projector.height)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: projector block is %dx%d, the virtual projector %dx%d: they must be the same output",
                         options.rig_name.c_str(), cal.projector.width, cal.projector.height, world.projector.width,
                         world.projector.height);
  auto scene = sim::default_scene(world);
  if (!scene) return scene.status();
  v->scene_ = std::move(*scene);
  if (options.object != "cone") {
    auto mesh = sim::load_object(options.object);
    if (!mesh) return mesh.status();
    v->scene_.mesh = std::move(*mesh);
    v->scene_.object = options.object;
  }
  v->scene_.appearance = options.appearance;
  if (!options.layout_path.empty()) {
    auto layout = markers::read_layout(options.layout_path);
    if (!layout) return layout.status();
    v->scene_.layout = std::move(*layout);
  } else {
    // The evenly spread layout of the paper's count (17 on the cone, 22 on the
    // bunny), as `fabmark layout spread` makes it.
    markers::SpreadConfig spread_config;
    spread_config.markers = options.object == "bunny" ? 22 : 17;
    auto spread = markers::spread_markers(v->scene_.mesh, options.object, spread_config);
    if (!spread) return spread.status();
    v->scene_.layout = std::move(*spread);
  }
  // The object sways through the working volume and turns, so tracking has work.
  v->scene_.trajectory.amplitude_mm = Eigen::Vector3d(30, 15, 25);
  v->scene_.trajectory.period_s = 8;
  v->scene_.trajectory.spin_rad_per_s = 0.25;
  v->scene_.trajectory.wobble_rad = 0.12;
  if (options.speed_mm_s > 0) {
    v->scene_.trajectory.sway_at(options.speed_mm_s);
    v->scene_.trajectory.spin_rad_per_s = options.spin_deg_s * std::numbers::pi / 180;
  }
  v->sim_ =
      std::make_unique<sim::SimRig>(world, render::SceneObject(v->scene_.mesh, v->scene_.layout, v->scene_.appearance),
                                    v->scene_.trajectory, options.real_time, options.seed);
  // The hand, given or made: a pointer, so that no optional is copied half made.
  sim::Occluder forearm;
  const sim::Occluder* occluder = options.occluder ? &*options.occluder : nullptr;
  if (occluder == nullptr && options.hand_radius_mm > 0) {
    forearm = sim::sweeping_forearm(v->scene_.mesh, v->scene_.trajectory.centre, options.hand_radius_mm, 150);
    occluder = &forearm;
  }
  if (occluder != nullptr) v->sim_->world().set_occluder(*occluder);
  // The estimation side gets the rig file's calibration, never the world's truth.
  v->tracker_ = std::make_unique<pipeline::RegistrationStage>(cal.ir, v->scene_.layout);
  const double record_s = options.seconds > 0 ? options.seconds : 3600;
  v->probe_ = std::make_unique<TruthProbe>(*v->tracker_, *v->sim_, v->scene_.layout,
                                           static_cast<std::size_t>(record_s * world.frame_rate_hz) + 16);
  v->projection_ = std::make_unique<pipeline::CrosshairStage>(cal.projector, cal.projector_from_left, v->scene_.layout);
  hal::Rig rig = v->sim_->rig();
  pipeline::ProjectionStage* projection = v->projection_.get();
  if (options.compensation) {
    // The offline calibration is what `fabmark calibrate rig` measured on this rig
    // and saved beside the rig file: the Gray-code pixel map and V, E per pixel.
    auto measured = pipeline::read_measured_projection(options.rig, options.rig_name, cal);
    if (!measured) return measured.status();
    v->measured_ = std::make_unique<pipeline::MeasuredProjection>(std::move(*measured));
    auto rgb =
        sim::SimRgbCamera::create(world, render::SceneObject(v->scene_.mesh, v->scene_.layout, v->scene_.appearance),
                                  v->sim_->trajectory(), v->sim_->timing(), v->sim_->projector(), options.seed + 11);
    if (!rgb) return rgb.status();
    v->rgb_ = std::move(*rgb);
    if (occluder != nullptr) v->rgb_->set_occluder(*occluder);
    pipeline::CompensationStageConfig cc =
        pipeline::compensation_stage_config(cal, v->scene_.layout, v->scene_.appearance);
    if (options.occlusion_spread >= 0) cc.options.occlusion_spread = options.occlusion_spread;
    cc.texture = options.texture;
    cc.textures = options.textures;
    auto stage = pipeline::CompensationStage::create(v->scene_.mesh, v->measured_->map, v->measured_->mixing, cc);
    if (!stage) return Status(stage.status()).prefix("the object '%s': ", options.object.c_str());
    v->compensation_ = std::move(*stage);
    rig.rgb = v->rgb_.get();
    projection = v->compensation_.get();
  }
  const sim::SimRig& simulated = *v->sim_;
  v->photon_ = std::make_unique<PhotonProbe>(
      *v->probe_, *projection, [&simulated](MonoNs t) { return simulated.pose_at(t); }, v->scene_.layout,
      v->projection_geometry(), static_cast<std::size_t>(record_s * world.frame_rate_hz) + 16);
  // The predictor follows the markers' centroid: the object turns about a point
  // near it, not about the model's origin.
  pipeline::ApplianceConfig loop = config;
  loop.prediction.centre_model = pipeline::layout_centroid(v->scene_.layout);
  v->appliance_ = std::make_unique<pipeline::Appliance>(rig, *v->photon_, *v->photon_, loop);
  return v;
}

}  // namespace fabmark::eval
