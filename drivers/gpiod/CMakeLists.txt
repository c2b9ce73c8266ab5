# SPDX-License-Identifier: MIT
# gpiod: IR strobe and camera trigger on GPIO lines (libgpiod v1).
add_library(fabmark_driver_gpiod gpiod_lines.cpp gpiod_strobe.cpp)
# libgpiod by name (-lgpiod), not the imported target's absolute .so path, so the
# static bench binaries (tests/hil) link libgpiod.a with the same target.
target_include_directories(fabmark_driver_gpiod SYSTEM PRIVATE ${LIBGPIOD_INCLUDE_DIRS})
target_link_libraries(fabmark_driver_gpiod PUBLIC fabmark_hal fabmark_driver_sys ${LIBGPIOD_LIBRARIES} PRIVATE
                      fabmark_warnings)
