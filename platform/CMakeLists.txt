# SPDX-License-Identifier: MIT
# platform: OS services that know nothing of vision.
add_library(fabmark_platform
  status.cpp
  log.cpp
  atomic_file.cpp
)
target_include_directories(fabmark_platform PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fabmark_platform PUBLIC Threads::Threads PRIVATE fabmark_warnings)
