# SPDX-License-Identifier: MIT
# Tests: unit/ (mocked HAL, fast), integration/ (virtual rig end to end), hil/
# (real kernel drivers in an emulated machine), fuzz/ (libFuzzer, clang only).
include(GoogleTest)

set(FABMARK_TEST_CACHE ${CMAKE_BINARY_DIR}/fabmark-cache)

# fabmark_test(NAME SOURCES ... LIBS ... [LABELS ...] [NEEDS_CALIBRATION] [EMULATED_IN_CI])
# EMULATED_IN_CI: CI also runs the binary on arm64 through qemu-aarch64 (the code
# whose behaviour depends on the CPU: vector paths, atomics and memory ordering,
# byte layouts, Eigen's and OpenCV's NEON paths). Its label gets the suffix _arm64
# (unit_arm64, tsan_arm64), so `-L unit` and `-L tsan` still select it and `-L _arm64`
# selects the emulated set; the target `emulated_tests` builds just those binaries.
function(fabmark_test name)
  cmake_parse_arguments(T "NEEDS_CALIBRATION;EMULATED_IN_CI" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gmock_main fabmark_warnings)
  target_compile_definitions(${name} PRIVATE FABMARK_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                                             FABMARK_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(T_EMULATED_IN_CI)
    set(T_LABELS ${T_LABELS}_arm64)
    set_property(GLOBAL APPEND PROPERTY FABMARK_EMULATED_TESTS ${name})
  endif()
  # One label per test binary: gtest_discover_tests flattens a label list into
  # separate property arguments.
  # Every test shares one cache of calibrated virtual rigs; the integration tests
  # (fabmark run, fabmarkd on the virtual rig) need it filled first, once.
  set(_props LABELS "${T_LABELS}" ENVIRONMENT "FABMARK_CACHE=${FABMARK_TEST_CACHE}")
  if(T_LABELS STREQUAL "integration" OR T_NEEDS_CALIBRATION)
    list(APPEND _props FIXTURES_REQUIRED virtual_rig_calibration)
  endif()
  gtest_discover_tests(${name} PROPERTIES ${_props} DISCOVERY_TIMEOUT 120)
endfunction()

foreach(kind unit integration)
  file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  foreach(dir ${_dirs})
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
get_property(_emulated GLOBAL PROPERTY FABMARK_EMULATED_TESTS)
add_custom_target(emulated_tests DEPENDS ${_emulated})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hil/CMakeLists.txt)
  add_subdirectory(hil)
endif()
if(FABMARK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(FABMARK_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
