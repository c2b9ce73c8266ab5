# SPDX-License-Identifier: MIT
# drivers: V4L2, libgpiod and DRM drivers against in-memory kernels (no devices).
# The in-memory kernel, shared with the hardware rig's test (tests/unit/cli): compiled once.
add_library(fabmark_test_fake_kernel STATIC fake_v4l2.cpp)
target_link_libraries(fabmark_test_fake_kernel PUBLIC fabmark_driver_sys GTest::gmock PRIVATE fabmark_warnings)
fabmark_test(drivers_test
  SOURCES sys_test.cpp v4l2_camera_test.cpp gpiod_strobe_test.cpp drm_projector_test.cpp
  LIBS fabmark_test_fake_kernel fabmark_driver_v4l2 fabmark_driver_gpiod fabmark_driver_drm EMULATED_IN_CI)
