# SPDX-License-Identifier: MIT
# pipeline: the real-time loop wiring stages to the HAL, and the stages on top of
# registration and compensation.
add_library(fabmark_pipeline appliance.cpp live_view.cpp frame_convert.cpp pose_predictor.cpp)
target_link_libraries(fabmark_pipeline PUBLIC fabmark_hal fabmark_geometry fabmark_markers fabmark_platform opencv_core PRIVATE fabmark_warnings)

add_library(fabmark_pipeline_stages registration_stage.cpp crosshair_stage.cpp)
target_link_libraries(fabmark_pipeline_stages PUBLIC fabmark_pipeline fabmark_registration fabmark_markers opencv_core
                      PRIVATE fabmark_warnings)

add_library(fabmark_pipeline_compensation compensation_stage.cpp compensation_inputs.cpp)
target_link_libraries(fabmark_pipeline_compensation PUBLIC fabmark_pipeline fabmark_compensation fabmark_render fabmark_rig
                      opencv_core PRIVATE fabmark_warnings)

# The offline calibration on the rig: drives the HAL like the loop, feeds the
# calibration and compensation algorithms.
add_library(fabmark_pipeline_calibration rig_capture.cpp rig_calibration_common.cpp rig_calibration_cameras.cpp
                                         rig_calibration_projector.cpp rig_calibration_surface.cpp)
target_link_libraries(fabmark_pipeline_calibration PUBLIC fabmark_pipeline fabmark_calibration fabmark_compensation fabmark_rig
                      fabmark_hal opencv_core PRIVATE fabmark_image opencv_imgproc fabmark_warnings)
