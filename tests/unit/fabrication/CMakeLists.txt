# SPDX-License-Identifier: MIT
fabmark_test(fabrication_test
  SOURCES layout_check_test.cpp refine_test.cpp fullcolour_test.cpp dual_fdm_test.cpp smoothing_design_test.cpp
  LIBS fabmark_fabrication fabmark_markers fabmark_geometry fabmark_image opencv_core)
fabmark_test(reimport_track_test
  SOURCES reimport_track_test.cpp
  LIBS fabmark_fabrication fabmark_sim fabmark_registration fabmark_markers fabmark_geometry opencv_core)
# The 3MF files read back by the 3MF Consortium's lib3mf (Debian: lib3mf-dev, test
# only; its pkg-config file names libzip, which the package does not bring, so the
# library is found directly). Required on the build machine (toolchain/bootstrap
# installs it); the arm64 cross build goes without it, as it has no arm64 package here.
find_library(LIB3MF_LIBRARY 3MF)
find_path(LIB3MF_INCLUDE_DIR Model/COM/NMR_DLLInterfaces.h PATH_SUFFIXES lib3mf)
if(LIB3MF_LIBRARY AND LIB3MF_INCLUDE_DIR)
  fabmark_test(lib3mf_readback_test
    SOURCES lib3mf_readback_test.cpp
    LIBS fabmark_fabrication fabmark_geometry fabmark_image opencv_core ${LIB3MF_LIBRARY})
  target_include_directories(lib3mf_readback_test SYSTEM PRIVATE ${LIB3MF_INCLUDE_DIR})
elseif(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "lib3mf-dev is missing (the 3MF read-back test needs it): run toolchain/bootstrap")
endif()
