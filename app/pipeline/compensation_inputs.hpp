// SPDX-License-Identifier: MIT
// What the compensation stage is built from, read from the rig file as calibration
// on the rig wrote it: the camera-projector pixel map and V, E per pixel (files
// beside the rig file), the calibrated RGB camera and the projector's measured
// response; and the printed object (layout and appearance) for A(0). One builder
// for the appliance on devices, on the virtual rig, and for `fabmark eval
// compensation`, so the evaluation measures the stage as it ships.
#pragma once

#include <string>

#include "app/compensation/colour_mixing.hpp"
#include "app/compensation/pixel_map.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark::pipeline {

struct MeasuredProjection {
  compensation::PixelMap map;
  compensation::ColourMixing mixing;
};

// Reads projector/pixel_map and radiometry/colour_mixing (relative to the rig
// file's folder) and checks them against the calibrated RGB camera and projector.
// `name` (the rig file's path) prefixes every message.
Result<MeasuredProjection> read_measured_projection(const rig::RigFile& file, const std::string& name,
                                                    const rig::ApplianceCalibration& cal);

// The stage as the appliance runs it: the proposed method (eq. (5) with the model's
// foreshortening), A(0) from the printed layout, the projector linearised with the
// measured response.
CompensationStageConfig compensation_stage_config(const rig::ApplianceCalibration& cal,
                                                  const markers::MarkerLayout& layout, markers::Appearance appearance);

}  // namespace fabmark::pipeline
