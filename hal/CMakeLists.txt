# SPDX-License-Identifier: MIT
# hal: the hardware interfaces and their value types, plus fakes for unit tests.
add_library(fabmark_hal INTERFACE)
target_link_libraries(fabmark_hal INTERFACE fabmark_platform)

add_library(fabmark_hal_fake fake/fake_camera.cpp fake/fake_projector.cpp)
target_link_libraries(fabmark_hal_fake PUBLIC fabmark_hal PRIVATE fabmark_warnings)
