# SPDX-License-Identifier: MIT
# eval: the appliance assembled on the virtual rig and the protocols that score it
# against the truth. With app/cli and the tests, the only users of app/sim.

# The faithful validity check (the paper's definition of a valid viewpoint is a
# rendering): placement's GA and eval placement use it.
add_library(fabmark_eval_faithful faithful_validity.cpp)
target_link_libraries(fabmark_eval_faithful PUBLIC fabmark_placement fabmark_sim fabmark_registration
                      PRIVATE fabmark_warnings)

# The appliance on the virtual rig, assembled as on hardware from a rig file, with
# the truth probes that score it.
add_library(fabmark_eval virtual_appliance.cpp compensation_eval.cpp compensation_scene.cpp compensation_motion.cpp
            image_metrics.cpp pose_verdict.cpp)
target_link_libraries(fabmark_eval PUBLIC fabmark_rig fabmark_sim fabmark_sim_rgb fabmark_markers fabmark_pipeline_stages
                      fabmark_pipeline_compensation fabmark_compensation fabmark_registration PRIVATE opencv_imgproc fabmark_warnings)
