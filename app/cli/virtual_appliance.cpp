// SPDX-License-Identifier: MIT
#include "app/cli/virtual_appliance.hpp"

#include "app/markers/spread.hpp"

namespace fabmark::cli {

Result<std::unique_ptr<VirtualAppliance>> VirtualAppliance::create(const VirtualApplianceOptions& options,
                                                                   const pipeline::ApplianceConfig& config) {
  std::unique_ptr<VirtualAppliance> v(new VirtualAppliance());
  auto scene = sim::default_scene(options.rig);
  if (!scene) return scene.status();
  v->scene_ = std::move(*scene);
  if (options.object != "cone") {
    auto mesh = sim::load_object(options.object);
    if (!mesh) return mesh.status();
    v->scene_.mesh = std::move(*mesh);
    v->scene_.object = options.object;
  }
  v->scene_.appearance = options.appearance;
  // The evenly spread layout of the paper's count (17 on the cone, 22 on the bunny),
  // as `fabmark layout spread` makes it.
  markers::SpreadConfig spread_config;
  spread_config.markers = options.object == "bunny" ? 22 : 17;
  auto spread = markers::spread_markers(v->scene_.mesh, options.object, spread_config);
  if (!spread) return spread.status();
  v->scene_.layout = std::move(*spread);
  // The object sways through the working volume and turns, so tracking has work.
  v->scene_.trajectory.amplitude_mm = Eigen::Vector3d(30, 15, 25);
  v->scene_.trajectory.period_s = 8;
  v->scene_.trajectory.spin_rad_per_s = 0.25;
  v->scene_.trajectory.wobble_rad = 0.12;
  v->sim_ = std::make_unique<sim::SimRig>(options.rig,
                                          sim::SceneObject(v->scene_.mesh, v->scene_.layout, v->scene_.appearance),
                                          v->scene_.trajectory, options.real_time, options.seed);
  v->tracker_ = std::make_unique<pipeline::RegistrationStage>(options.rig.ir, v->scene_.layout);
  const double record_s = options.seconds > 0 ? options.seconds : 3600;
  v->probe_ = std::make_unique<TruthProbe>(*v->tracker_, *v->sim_, v->scene_.layout,
                                           static_cast<std::size_t>(record_s * options.rig.frame_rate_hz) + 16);
  v->projection_ =
      std::make_unique<pipeline::CrosshairStage>(options.rig.projector, options.rig.rgb_from_left, v->scene_.layout);
  v->appliance_ = std::make_unique<pipeline::Appliance>(v->sim_->rig(), *v->probe_, *v->projection_, config);
  return v;
}

}  // namespace fabmark::cli
