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
  if (options.further_layouts.size() + 1 > pipeline::kMaxObjects)
    return Status::error(ErrorCode::invalid_argument, "%zu further objects: the loop tracks at most %zu objects",
                         options.further_layouts.size(), pipeline::kMaxObjects);
  v->layouts_.push_back(v->scene_.layout);
  std::vector<geometry::TriangleMesh>& further_meshes = v->further_meshes_;
  for (const std::string& path : options.further_layouts) {
    auto layout = markers::read_layout(path);
    if (!layout) return layout.status();
    auto mesh = sim::load_object(layout->mesh);
    if (!mesh) return Status(mesh.status()).prefix("%s: its mesh '%s': ", path.c_str(), layout->mesh.c_str());
    v->further_objects_.push_back(layout->mesh);
    v->layouts_.push_back(std::move(*layout));
    further_meshes.push_back(std::move(*mesh));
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
  // Several objects: each has its own place (side by side; two rows for three or
  // four, the IR cameras' field at 500 mm being about 350 x 260 mm) and sways on
  // its own, less far, at its own period and spin.
  const std::size_t objects = v->layouts_.size();
  const auto place_of = [objects](std::size_t k) {
    if (objects == 1) return Eigen::Vector3d::Zero().eval();
    return Eigen::Vector3d(k % 2 == 0 ? -75 : 75, objects == 2 ? 0.0 : (k / 2 == 0 ? -60 : 60), 0);
  };
  if (objects > 1) {
    v->scene_.trajectory.centre.t += place_of(0);
    v->scene_.trajectory.amplitude_mm = Eigen::Vector3d(12, 8, 25);
  }
  for (std::size_t k = 1; k < objects; ++k) {
    sim::Trajectory t = v->scene_.trajectory;
    const Eigen::Vector3d middle = further_meshes[k - 1].bounds().centre().cast<double>();
    t.centre.t = world.working_centre_left + place_of(k) - t.centre.R * middle;
    t.period_s = v->scene_.trajectory.period_s * (1.0 + 0.27 * static_cast<double>(k));
    t.spin_rad_per_s = v->scene_.trajectory.spin_rad_per_s * (k % 2 == 0 ? 1.3 : -0.8);
    v->further_trajectories_.push_back(t);
  }
  v->sim_ =
      std::make_unique<sim::SimRig>(world, render::SceneObject(v->scene_.mesh, v->scene_.layout, v->scene_.appearance),
                                    v->scene_.trajectory, options.real_time, options.seed);
  for (std::size_t k = 1; k < objects; ++k) {
    const sim::Trajectory& t = v->further_trajectories_[k - 1];
    v->sim_->world().add_object(render::SceneObject(further_meshes[k - 1], v->layouts_[k], v->scene_.appearance),
                                [&t](double s) { return t.at(s); });
  }
  // The hand, given or made: a pointer, so that no optional is copied half made.
  sim::Occluder forearm;
  const sim::Occluder* occluder = options.occluder ? &*options.occluder : nullptr;
  if (occluder == nullptr && options.hand_radius_mm > 0) {
    forearm = sim::sweeping_forearm(v->scene_.mesh, v->scene_.trajectory.centre, options.hand_radius_mm, 150);
    occluder = &forearm;
  }
  if (occluder != nullptr) v->sim_->world().set_occluder(*occluder);
  // The estimation side gets the rig file's calibration, never the world's truth.
  pipeline::PoseStage* tracker = nullptr;
  if (objects == 1) {
    v->tracker_ = std::make_unique<pipeline::RegistrationStage>(cal.ir, v->scene_.layout);
    tracker = v->tracker_.get();
  } else {
    v->objects_tracker_ = std::make_unique<pipeline::ObjectsRegistrationStage>(cal.ir, v->layouts_);
    tracker = v->objects_tracker_.get();
  }
  const double record_s = options.seconds > 0 ? options.seconds : 3600;
  v->probe_ = std::make_unique<TruthProbe>(*tracker, *v->sim_, v->scene_.layout,
                                           static_cast<std::size_t>(record_s * world.frame_rate_hz) + 16);
  if (objects > 1) {
    std::vector<const markers::MarkerLayout*> further;
    std::vector<std::function<geometry::RigidTransform(MonoNs)>> truth_at;
    const sim::SimRig& simulated = *v->sim_;
    for (std::size_t k = 1; k < objects; ++k) {
      further.push_back(&v->layouts_[k]);
      const sim::Trajectory& t = v->further_trajectories_[k - 1];
      truth_at.emplace_back(
          [&simulated, &t](MonoNs at) { return t.at(static_cast<double>(at - simulated.timing().start_ns) * 1e-9); });
    }
    v->probe_->score_further(further, std::move(truth_at));
  }
  v->projection_ = std::make_unique<pipeline::CrosshairStage>(cal.projector, cal.projector_from_left, v->layouts_);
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
    for (std::size_t k = 1; k < objects; ++k) {
      const sim::Trajectory& t = v->further_trajectories_[k - 1];
      v->rgb_->add_object(render::SceneObject(further_meshes[k - 1], v->layouts_[k], v->scene_.appearance),
                          [&t](double at) { return t.at(at); });
    }
    if (occluder != nullptr) v->rgb_->set_occluder(*occluder);
    pipeline::CompensationStageConfig cc =
        pipeline::compensation_stage_config(cal, v->scene_.layout, v->scene_.appearance);
    if (options.occlusion_spread >= 0) cc.options.occlusion_spread = options.occlusion_spread;
    cc.texture = options.texture;
    cc.textures = options.textures;
    for (std::size_t k = 1; k < objects; ++k) cc.further.push_back({further_meshes[k - 1], v->layouts_[k]});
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
  loop.prediction.centre_model = v->scene_.layout.centroid();
  for (std::size_t k = 1; k < objects; ++k) loop.object_centres.push_back(v->layouts_[k].centroid());
  v->appliance_ = std::make_unique<pipeline::Appliance>(rig, *v->photon_, *v->photon_, loop);
  return v;
}

}  // namespace fabmark::eval
