# SPDX-License-Identifier: MIT
# platform: OS services that know nothing of vision.
add_library(fabmark_platform
  status.cpp
  log.cpp
  atomic_file.cpp
  file_kind.cpp
  realtime.cpp
  allocation_exempt.cpp
  sd_notify.cpp
  child_deadline.cpp
  data_file.cpp
)
target_include_directories(fabmark_platform PUBLIC ${PROJECT_SOURCE_DIR})
# A program in the build tree finds the shipped data in the source tree (data_file.hpp).
set_source_files_properties(data_file.cpp PROPERTIES COMPILE_DEFINITIONS
                            FABMARK_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
target_link_libraries(fabmark_platform PUBLIC Threads::Threads PRIVATE fabmark_warnings)

# Linked into executables that prove "no allocation after start-up" (it replaces
# the process's allocator entry points, so it is never part of fabmark_platform).
add_library(fabmark_allocation_counter OBJECT allocation_counter.cpp)
target_include_directories(fabmark_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fabmark_allocation_counter PUBLIC fabmark_platform PRIVATE fabmark_warnings)
