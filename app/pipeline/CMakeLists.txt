# SPDX-License-Identifier: MIT
# pipeline: the real-time loop wiring stages to the HAL.
add_library(fabmark_pipeline appliance.cpp)
target_link_libraries(fabmark_pipeline PUBLIC fabmark_hal fabmark_geometry fabmark_platform PRIVATE fabmark_warnings)
