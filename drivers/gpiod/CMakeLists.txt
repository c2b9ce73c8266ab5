# SPDX-License-Identifier: MIT
# gpiod: IR strobe and camera trigger on GPIO lines (libgpiod v1).
add_library(fabmark_driver_gpiod gpiod_lines.cpp gpiod_strobe.cpp)
target_link_libraries(fabmark_driver_gpiod PUBLIC fabmark_hal fabmark_driver_sys PRIVATE PkgConfig::LIBGPIOD
                      fabmark_warnings)
