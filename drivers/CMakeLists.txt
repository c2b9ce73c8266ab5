# SPDX-License-Identifier: MIT
# drivers: HAL implementations for real hardware, one folder per kernel interface.
# sys/ (the injectable system calls) comes first: every driver links it.
foreach(driver sys v4l2 gpiod drm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${driver}/CMakeLists.txt)
    add_subdirectory(${driver})
  endif()
endforeach()
