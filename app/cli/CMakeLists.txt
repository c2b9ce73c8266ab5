# SPDX-License-Identifier: MIT
# cli: the `fabmark` command (and, with the pipeline, the `fabmarkd` daemon).
add_library(fabmark_cli_args args.cpp)
target_link_libraries(fabmark_cli_args PUBLIC fabmark_platform PRIVATE fabmark_warnings)

# Choosing and assembling a rig (the only place that does, ARCHITECTURE.md): the
# hardware rig over the drivers, the virtual rig over app/sim, the appliance on
# either. A library so fabmark, fabmarkd and the tests share it.
add_library(fabmark_cli_assembly hardware_rig.cpp hardware_appliance.cpp camera_flow_log.cpp scanout_copy.cpp rig_option.cpp rig_calibration_run.cpp)
target_link_libraries(fabmark_cli_assembly PUBLIC fabmark_cli_args fabmark_rig fabmark_driver_v4l2 fabmark_driver_gpiod
                      fabmark_driver_drm fabmark_eval fabmark_sim fabmark_markers fabmark_pipeline_stages
                      fabmark_pipeline_compensation fabmark_compensation fabmark_sim_rgb fabmark_pipeline_calibration
                      PRIVATE opencv_imgproc fabmark_warnings)

add_executable(fabmark main.cpp cmd_mesh.cpp cmd_sim.cpp cmd_layout.cpp cmd_run.cpp run_report.cpp compensation_report.cpp world_report.cpp
  cmd_calibrate.cpp cmd_calibrate_projector.cpp cmd_calibrate_rig.cpp cmd_bench.cpp cmd_bench_hil.cpp cmd_bench_loop.cpp cmd_bench_soak.cpp bench_histogram.cpp
  cmd_eval.cpp cmd_eval_compensation.cpp cmd_eval_calibration.cpp error_plot.cpp cmd_pose.cpp cmd_eval_pose.cpp eval_plot.cpp cmd_eval_detection.cpp detection_plot.cpp cmd_eval_scenes.cpp cmd_eval_occlusion.cpp cmd_eval_objects.cpp
  cmd_place.cpp cmd_export.cpp cmd_eval_placement.cpp placement_setup.cpp placement_held_out.cpp place_coverage.cpp placement_report.cpp progress_bar.cpp
  $<TARGET_OBJECTS:fabmark_allocation_counter>)
target_link_libraries(fabmark PRIVATE fabmark_cli_args fabmark_geometry fabmark_image fabmark_sim fabmark_markers
                                      fabmark_pipeline_stages fabmark_calibration fabmark_cli_assembly fabmark_hal_fake
                                      fabmark_compensation fabmark_sim_rgb fabmark_pipeline_compensation fabmark_registration
                                      fabmark_eval_faithful fabmark_fabrication opencv_imgproc
                                      fabmark_warnings)

# fabmarkd's config reader, a library of its own so tests and the fuzzer link it.
add_library(fabmark_daemon_config daemon_config.cpp daemon_config_schema.cpp)
target_link_libraries(fabmark_daemon_config PUBLIC fabmark_cli_args fabmark_rig fabmark_markers fabmark_compensation
                      PRIVATE fabmark_warnings)

add_executable(fabmarkd fabmarkd.cpp $<TARGET_OBJECTS:fabmark_allocation_counter>)
target_link_libraries(fabmarkd PRIVATE fabmark_daemon_config fabmark_control fabmark_cli_assembly fabmark_cli_args fabmark_sim fabmark_markers fabmark_pipeline_stages
                                       fabmark_pipeline_compensation fabmark_compensation fabmark_sim_rgb opencv_imgproc
                                       fabmark_warnings)
