# SPDX-License-Identifier: MIT
# placement: candidate sites, viewpoints, the fast and faithful validity models,
# the minimal generation gap genetic algorithm and its checkpoints.
add_library(fabmark_placement
  candidate_sites.cpp
  viewpoints.cpp
  visibility_table.cpp
  genome.cpp
  fast_model.cpp
  worker_pool.cpp
  mgg.cpp
  checkpoint.cpp
)
target_link_libraries(fabmark_placement PUBLIC fabmark_markers fabmark_geometry fabmark_platform Eigen3::Eigen
                      PRIVATE fabmark_warnings)

# The faithful check renders with the virtual rig (see faithful_validity.hpp).
add_library(fabmark_placement_faithful faithful_validity.cpp)
target_link_libraries(fabmark_placement_faithful PUBLIC fabmark_placement fabmark_sim fabmark_registration
                      PRIVATE fabmark_warnings)

