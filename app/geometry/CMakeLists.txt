# SPDX-License-Identifier: MIT
# geometry: camera models, stereo, rigid fits, meshes and spatial queries.
add_library(fabmark_geometry
  camera_model.cpp
  rigid_transform.cpp
  stereo.cpp
  mesh.cpp
  mesh_io_ply.cpp
  mesh_io_obj_stl.cpp
  mesh_io_format.cpp
  primitives.cpp
  bvh.cpp
  surface_sampling.cpp
)
target_link_libraries(fabmark_geometry PUBLIC fabmark_platform Eigen3::Eigen PRIVATE fabmark_warnings)
