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

