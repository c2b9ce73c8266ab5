# SPDX-License-Identifier: MIT
# app: the appliance and its algorithms, a folder per concern (ARCHITECTURE.md).
# Order matters: each concern may use those listed before it.
foreach(concern image geometry rig markers render sim registration compensation calibration placement fabrication pipeline eval control cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()
