fabmark_test(geometry_test
  SOURCES camera_model_test.cpp rigid_transform_test.cpp stereo_test.cpp mesh_test.cpp mesh_io_test.cpp bvh_test.cpp
          mesh_uv_test.cpp
  LIBS fabmark_geometry opencv_core EMULATED_IN_CI)
