# SPDX-License-Identifier: MIT
# Finds OpenCV core and imgproc without OpenCVConfig.cmake. Debian ships that config
# only in the full libopencv-dev, which also insists that every module is installed;
# the design card allows core and imgproc only, and a cross sysroot has just those.
# Defines the imported targets opencv_core and opencv_imgproc.
find_path(OpenCVCoreImgproc_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
find_library(OpenCVCoreImgproc_CORE_LIBRARY NAMES opencv_core)
find_library(OpenCVCoreImgproc_IMGPROC_LIBRARY NAMES opencv_imgproc)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVCoreImgproc
  REQUIRED_VARS OpenCVCoreImgproc_INCLUDE_DIR OpenCVCoreImgproc_CORE_LIBRARY
                OpenCVCoreImgproc_IMGPROC_LIBRARY)

if(OpenCVCoreImgproc_FOUND AND NOT TARGET opencv_core)
  add_library(opencv_core UNKNOWN IMPORTED)
  set_target_properties(opencv_core PROPERTIES
    IMPORTED_LOCATION ${OpenCVCoreImgproc_CORE_LIBRARY}
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES ${OpenCVCoreImgproc_INCLUDE_DIR}
    INTERFACE_INCLUDE_DIRECTORIES ${OpenCVCoreImgproc_INCLUDE_DIR})
  add_library(opencv_imgproc UNKNOWN IMPORTED)
  set_target_properties(opencv_imgproc PROPERTIES
    IMPORTED_LOCATION ${OpenCVCoreImgproc_IMGPROC_LIBRARY}
    INTERFACE_LINK_LIBRARIES opencv_core)
endif()
mark_as_advanced(OpenCVCoreImgproc_INCLUDE_DIR OpenCVCoreImgproc_CORE_LIBRARY
                 OpenCVCoreImgproc_IMGPROC_LIBRARY)
