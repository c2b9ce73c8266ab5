// SPDX-License-Identifier: MIT
#include "app/cli/hardware_appliance.hpp"
#include "platform/data_file.hpp"

#include <algorithm>

#include "app/markers/layout_io.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/pipeline/frame_convert.hpp"

namespace fabmark::cli {
namespace {

Status same_size(const std::string& file, const char* camera, const hal::CameraMode& mode,
                 const geometry::PinholeCamera& calibrated) {
  if (mode.width == calibrated.width && mode.height == calibrated.height) return Status::ok();
  return Status::error(ErrorCode::invalid_argument,
                       "%s: devices/%s delivers %dx%d but the %s block was calibrated at %dx%d: set the device's "
                       "width/height to the calibration's, or calibrate at this size",
                       file.c_str(), camera, mode.width, mode.height, camera, calibrated.width, calibrated.height);
}

}  // namespace

Result<std::unique_ptr<HardwareAppliance>> HardwareAppliance::create(const HardwareApplianceOptions& options,
                                                                     pipeline::ApplianceConfig config,
                                                                     RigOpener open_rig, void* context) {
  const std::string& file = options.rig_name;
  if (!options.rig.devices)
    return Status::error(ErrorCode::not_found, "%s: no 'devices' section: nothing to open on this machine",
                         file.c_str());
  auto cal = rig::appliance_calibration(options.rig, file);
  if (!cal) return cal.status();
  std::unique_ptr<HardwareAppliance> h(new HardwareAppliance());
  if (options.layout_path.empty())
    return Status::error(ErrorCode::not_found,
                         "no marker layout: name the printed object's layout file (fabmarkd: 'layout:', fabmark run: "
                         "--layout)");
  auto layout = markers::read_layout(options.layout_path);
  if (!layout) return layout.status();
  h->layouts_.push_back(std::move(*layout));
  if (options.further_layout_paths.size() + 1 > pipeline::kMaxObjects)
    return Status::error(ErrorCode::invalid_argument, "%zu further objects: the loop tracks at most %zu objects",
                         options.further_layout_paths.size(), pipeline::kMaxObjects);
  for (const std::string& path : options.further_layout_paths) {
    auto further = markers::read_layout(path);
    if (!further) return further.status();
    h->layouts_.push_back(std::move(*further));
  }
  const markers::MarkerLayout& first = h->layouts_.front();

  if (options.compensation) {
    // The stage's inputs, read before any device opens so a missing calibration is
    // reported without touching the hardware: the printed object's mesh (the
    // layout names it), the pixel map and V, E that calibrate rig measured.
    const std::string bunny_ply = options.bunny_ply.empty() ? data_file("bunny.ply") : options.bunny_ply;
    auto mesh = markers::load_object(first.mesh, bunny_ply);
    if (!mesh)
      return Status(mesh.status()).prefix("%s: the object's mesh (the layout's 'mesh'): ", options.layout_path.c_str());
    h->mesh_ = std::move(*mesh);
    for (std::size_t k = 1; k < h->layouts_.size(); ++k) {
      auto further = markers::load_object(h->layouts_[k].mesh, bunny_ply);
      if (!further)
        return Status(further.status())
            .prefix("%s: the object's mesh (the layout's 'mesh'): ", options.further_layout_paths[k - 1].c_str());
      h->further_meshes_.push_back(std::move(*further));
    }
    auto measured = pipeline::read_measured_projection(options.rig, file, *cal);
    if (!measured) return measured.status();
    h->measured_ = std::make_unique<pipeline::MeasuredProjection>(std::move(*measured));
  }

  HardwareRigNeeds needs;
  needs.rgb = options.compensation;
  needs.projector_writeback = options.scanout_copy;
  auto devices = open_rig != nullptr ? open_rig(*options.rig.devices, file, needs, context)
                                     : HardwareRig::open_real(*options.rig.devices, file, needs);
  if (!devices) return devices.status();
  h->devices_ = std::move(*devices);
  HardwareRig& d = *h->devices_;
  FABMARK_TRY(same_size(file, "ir_left", d.ir_left()->mode(), cal->ir.left));
  FABMARK_TRY(same_size(file, "ir_right", d.ir_right()->mode(), cal->ir.right));
  const hal::DisplayMode shown = d.projector()->mode();
  if (shown.width != cal->projector.width || shown.height != cal->projector.height)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the projector shows %dx%d but the projector block was calibrated at %dx%d: set "
                         "devices/projector width/height to the calibration's",
                         file.c_str(), shown.width, shown.height, cal->projector.width, cal->projector.height);
  const double camera_hz = 1.0 / d.ir_left()->mode().frame_interval_s;
  h->rate_hz_ = options.rate_hz > 0 ? options.rate_hz : std::min(camera_hz, shown.refresh_hz);
  config.frame_rate_hz = h->rate_hz_;
  const rig::StrobeDevice& s = *options.rig.devices->strobe;
  config.strobe = hal::StrobePulse{ms_to_ns(s.width_ms), ms_to_ns(s.delay_ms)};
  if (h->layouts_.size() == 1)
    h->tracker_ = std::make_unique<pipeline::RegistrationStage>(cal->ir, first);
  else
    h->tracker_ = std::make_unique<pipeline::ObjectsRegistrationStage>(cal->ir, h->layouts_);
  hal::Rig rig = d.rig();
  pipeline::ProjectionStage* projection = nullptr;
  if (options.compensation) {
    FABMARK_TRY(same_size(file, "rgb", d.rgb()->mode(), cal->rgb));
    FABMARK_TRY(pipeline::rgb_format_supported(d.rgb()->mode().format, "rgb"));
    pipeline::CompensationStageConfig cc = pipeline::compensation_stage_config(*cal, first, options.appearance);
    cc.texture = options.texture;
    cc.textures = options.textures;
    for (std::size_t k = 1; k < h->layouts_.size(); ++k)
      cc.further.push_back({h->further_meshes_[k - 1], h->layouts_[k]});
    auto stage = pipeline::CompensationStage::create(h->mesh_, h->measured_->map, h->measured_->mixing, cc);
    if (!stage)
      return Status(stage.status())
          .prefix("%s: the object's mesh '%s': ", options.layout_path.c_str(), first.mesh.c_str());
    h->compensation_ = std::move(*stage);
    projection = h->compensation_.get();
  } else {
    h->projection_ = std::make_unique<pipeline::CrosshairStage>(cal->projector, cal->projector_from_left, h->layouts_);
    rig.rgb = nullptr;  // the cross-hair projection does not observe the RGB camera
    projection = h->projection_.get();
  }
  // The predictor follows the markers' centroid: the object turns about a point
  // near it, not about the model's origin.
  config.prediction.centre_model = first.centroid();
  for (std::size_t k = 1; k < h->layouts_.size(); ++k) config.object_centres.push_back(h->layouts_[k].centroid());
  h->appliance_ = std::make_unique<pipeline::Appliance>(rig, *h->tracker_, *projection, config);
  return h;
}

}  // namespace fabmark::cli
