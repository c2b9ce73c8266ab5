# SPDX-License-Identifier: MIT
# sys: the system calls every driver makes, injectable for unit tests.
add_library(fabmark_driver_sys sys.cpp)
target_link_libraries(fabmark_driver_sys PUBLIC fabmark_platform PRIVATE fabmark_warnings)
