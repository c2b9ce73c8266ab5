#SPDX - License - Identifier : MIT
fabmark_test(drivers_test SOURCES fake_v4l2.cpp v4l2_camera_test.cpp LIBS fabmark_driver_v4l2)
