# SPDX-License-Identifier: MIT
# cli: the `fabmark` command (and, with the pipeline, the `fabmarkd` daemon).
add_library(fabmark_cli_args args.cpp)
target_link_libraries(fabmark_cli_args PUBLIC fabmark_platform PRIVATE fabmark_warnings)

add_executable(fabmark main.cpp cmd_mesh.cpp cmd_sim.cpp cmd_layout.cpp cmd_pose.cpp cmd_eval_pose.cpp eval_plot.cpp)
target_link_libraries(fabmark PRIVATE fabmark_cli_args fabmark_geometry fabmark_image fabmark_sim fabmark_markers fabmark_registration
                                      fabmark_warnings)
target_compile_definitions(fabmark PRIVATE FABMARK_BUNNY_PLY="${PROJECT_SOURCE_DIR}/tests/data/bunny.ply")
