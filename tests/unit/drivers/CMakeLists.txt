# SPDX-License-Identifier: MIT
# drivers: V4L2, libgpiod and DRM drivers against in-memory kernels (no devices).
fabmark_test(drivers_test
  SOURCES fake_v4l2.cpp sys_test.cpp v4l2_camera_test.cpp gpiod_strobe_test.cpp drm_projector_test.cpp
  LIBS fabmark_driver_v4l2 fabmark_driver_gpiod fabmark_driver_drm EMULATED_IN_CI)
