# SPDX-License-Identifier: MIT
# fabmark: embedded real-time projection mapping with diminishable fabricated markers.
cmake_minimum_required(VERSION 3.25)
project(fabmark VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/toolchain/cmake)

option(FABMARK_BUILD_TESTS "Build unit and integration tests" ON)
option(FABMARK_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
option(FABMARK_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
# Off: no debug sections (-g0 after the build type's -g). The code is the same (GCC's
# -g never changes what is generated); CI builds this way: compiling a test file
# took 8.1 s instead of 11.8 s.
option(FABMARK_DEBUG_INFO "Debug information in RelWithDebInfo and Debug builds" ON)
set(FABMARK_SANITIZE "" CACHE STRING "Sanitizers for the whole build: '', 'address;undefined' or 'thread'")

# Project code is warning-free; third-party headers come in as SYSTEM includes.
add_library(fabmark_warnings INTERFACE)
target_compile_options(fabmark_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)

if(NOT FABMARK_DEBUG_INFO)
  add_compile_options(-g0)
endif()

if(FABMARK_SANITIZE)
  list(JOIN FABMARK_SANITIZE "," _san)
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_san})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCVCoreImgproc REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(platform)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(app)
include(packaging)

if(FABMARK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
