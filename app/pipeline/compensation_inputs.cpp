// SPDX-License-Identifier: MIT
#include "app/pipeline/compensation_inputs.hpp"

#include "app/compensation/calibration_files.hpp"

namespace fabmark::pipeline {

Result<MeasuredProjection> read_measured_projection(const rig::RigFile& file, const std::string& name,
                                                    const rig::ApplianceCalibration& cal) {
  if (!file.projector || file.projector->pixel_map.empty() || !file.radiometry ||
      file.radiometry->colour_mixing.empty())
    return Status::error(
        ErrorCode::not_found,
        "%s: no measured pixel map and colour mixing (projector/pixel_map, radiometry/"
        "colour_mixing): compensation needs them; run fabmark calibrate rig --rig %s -o CALIBRATED.yaml",
        name.c_str(), name.c_str());
  auto map = compensation::read_pixel_map(rig::rig_relative_path(file, file.projector->pixel_map));
  if (!map) return Status(map.status()).prefix("%s: projector/pixel_map: ", name.c_str());
  auto mixing = compensation::read_colour_mixing(rig::rig_relative_path(file, file.radiometry->colour_mixing));
  if (!mixing) return Status(mixing.status()).prefix("%s: radiometry/colour_mixing: ", name.c_str());
  if (map->camera_width != cal.rgb.width || map->camera_height != cal.rgb.height ||
      map->projector_width != cal.projector.width || map->projector_height != cal.projector.height)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the pixel map is %dx%d -> %dx%d, the rig's RGB camera and projector %dx%d and %dx%d: "
                         "recalibrate (fabmark calibrate rig)",
                         name.c_str(), map->camera_width, map->camera_height, map->projector_width,
                         map->projector_height, cal.rgb.width, cal.rgb.height, cal.projector.width,
                         cal.projector.height);
  if (mixing->width != cal.rgb.width || mixing->height != cal.rgb.height)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the colour mixing is %dx%d, the rig's RGB camera %dx%d: recalibrate (fabmark calibrate "
                         "rig)",
                         name.c_str(), mixing->width, mixing->height, cal.rgb.width, cal.rgb.height);
  return MeasuredProjection{std::move(*map), std::move(*mixing)};
}

CompensationStageConfig compensation_stage_config(const rig::ApplianceCalibration& cal,
                                                  const markers::MarkerLayout& layout, markers::Appearance appearance) {
  CompensationStageConfig c;
  c.rgb = cal.rgb;
  c.rgb_from_left = cal.rgb_from_left;
  c.options.method = compensation::Method::proposed;
  c.options.foreshortening = true;
  c.layout = layout;
  c.appearance = appearance;
  if (cal.radiometry && !cal.radiometry->gamma.isOnes()) c.linearise = rig::linearising_table(*cal.radiometry);
  return c;
}

}  // namespace fabmark::pipeline
