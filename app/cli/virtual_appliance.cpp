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
  hal::Rig rig = v->sim_->rig();
  pipeline::ProjectionStage* projection = v->projection_.get();
  if (options.compensation) {
    // Offline calibration first, as on the appliance: Gray code and V, E on a white
    // plane at the calibration distance, through the simulated RGB camera.
    auto camera = sim::RgbCapture::create(options.rig, options.seed + 7);
    if (!camera) return camera.status();
    auto cal = calibrate(options.rig, *camera, options.calibration_dir);
    if (!cal) return cal.status();
    v->calibration_ = std::make_unique<Calibrated>(std::move(*cal));
    auto rgb =
        sim::SimRgbCamera::create(options.rig, sim::SceneObject(v->scene_.mesh, v->scene_.layout, v->scene_.appearance),
                                  v->sim_->trajectory(), v->sim_->timing(), v->sim_->projector(), options.seed + 11);
    if (!rgb) return rgb.status();
    v->rgb_ = std::move(*rgb);
    pipeline::CompensationStageConfig cc;
    cc.rgb = options.rig.rgb;
    cc.rgb_from_left = options.rig.rgb_from_left;
    // The proposed method as `fabmark eval compensation` measures it: eq. (5), the
    // model's foreshortening, and A(0) from the printed layout.
    cc.options.method = compensation::Method::proposed;
    cc.options.foreshortening = true;
    cc.layout = v->scene_.layout;
    cc.appearance = v->scene_.appearance;
    auto stage = pipeline::CompensationStage::create(v->scene_.mesh, v->calibration_->map, v->calibration_->mixing, cc);
    if (!stage) return stage.status();
    v->compensation_ = std::move(*stage);
    rig.rgb = v->rgb_.get();
    projection = v->compensation_.get();
  }
  v->appliance_ = std::make_unique<pipeline::Appliance>(rig, *v->probe_, *projection, config);
  return v;
}

}  // namespace fabmark::cli
